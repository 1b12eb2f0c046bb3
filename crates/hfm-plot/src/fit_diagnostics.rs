//! Identification diagnostics: the residuals' power spectra, the
//! estimates' correlation matrix, the optimisation trace.

use crate::error::{PlotError, Result};
use crate::frame::{self, Key, KeyKind};
use crate::style::{self, TICK_PX};
use crate::{Figure, Options};
use hfm_core::identify::diagnostics::Spectrum;
use hfm_core::identify::TraceStep;
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

/// The residual spectra of [`SpectrumView`]'s recordings.
#[derive(Debug, Clone, Copy)]
pub struct SpectrumView<'a> {
    /// One per recording: its label and spectrum.
    pub series: &'a [(&'a str, &'a Spectrum)],
    /// The white-noise level of the expected marker noise, m^2/Hz
    /// (`2 sigma^2 / rate`), drawn dashed.
    pub noise_level: Option<f64>,
}

impl Figure for SpectrumView<'_> {
    fn default_size(&self) -> (u32, u32) {
        (1100, 640)
    }

    fn draw<DB: DrawingBackend>(
        &self,
        area: &DrawingArea<DB, Shift>,
        opts: &Options,
    ) -> Result<()> {
        let points = || {
            self.series.iter().flat_map(|(_, s)| {
                (s.frequency.iter().zip(&s.density))
                    .filter(|(f, d)| **f > 0.0 && **d > 0.0)
                    .map(|(f, d)| (*f, d.log10()))
            })
        };
        if points().next().is_none() {
            return Err(PlotError::NoData {
                what: "spectrum: no positive density",
            });
        }
        let f_hi = points().map(|p| p.0).fold(0.0, f64::max);
        let mut lo = points().map(|p| p.1).fold(f64::INFINITY, f64::min);
        let mut hi = points().map(|p| p.1).fold(f64::NEG_INFINITY, f64::max);
        if let Some(n) = self.noise_level.filter(|n| *n > 0.0) {
            lo = lo.min(n.log10());
            hi = hi.max(n.log10());
        }
        let title = opts.title_or("Residual spectrum (Welch, Hann windows)");
        let body = frame::header(area, &title, opts.caption.as_deref())?;
        let mut keys: Vec<Key> = (self.series.iter().enumerate())
            .map(|(i, (l, _))| Key::new(l.to_string(), style::category(i), KeyKind::Line(2)))
            .collect();
        if self.noise_level.is_some() {
            keys.push(Key::new(
                "white noise of the expected marker noise",
                BLACK,
                KeyKind::Dashed(2),
            ));
        }
        let main = frame::legend_footer(&body, &keys)?;
        let mut c = frame::chart(
            &main,
            &frame::Axes {
                x: (0.0, f_hi),
                y: (lo - 0.3, hi + 0.3),
                x_desc: "frequency (Hz)",
                y_desc: "log10 density (m^2/Hz per axis)",
                equal: false,
                grid: true,
                ticks: (10, 8),
            },
        )?;
        for (i, (_, s)) in self.series.iter().enumerate() {
            frame::polyline(
                &mut c,
                (s.frequency.iter().zip(&s.density))
                    .filter(|(f, d)| **f > 0.0 && **d > 0.0)
                    .map(|(f, d)| (*f, d.log10())),
                style::category(i).stroke_width(2),
                None,
            )?;
        }
        if let Some(n) = self.noise_level.filter(|n| *n > 0.0) {
            c.draw_series(DashedLineSeries::new(
                [(0.0, n.log10()), (f_hi, n.log10())],
                8,
                6,
                BLACK.stroke_width(2),
            ))?;
        }
        Ok(())
    }
}

/// The correlation matrix of the estimates as coloured cells.
#[derive(Debug, Clone, Copy)]
pub struct CorrelationView<'a> {
    /// The estimates' names (rows and columns).
    pub names: &'a [String],
    /// The rows.
    pub matrix: &'a [Vec<f64>],
}

/// A diverging colour for a correlation in [-1, 1]: blue, white, red.
fn diverging(v: f64) -> RGBColor {
    let v = if v.is_finite() {
        v.clamp(-1.0, 1.0)
    } else {
        0.0
    };
    let mix = |a: f64, b: f64, w: f64| (a + w * (b - a)).round() as u8;
    let (to, w) = if v < 0.0 {
        ((33.0, 102.0, 172.0), -v)
    } else {
        ((178.0, 24.0, 43.0), v)
    };
    RGBColor(
        mix(255.0, to.0, w),
        mix(255.0, to.1, w),
        mix(255.0, to.2, w),
    )
}

impl Figure for CorrelationView<'_> {
    fn default_size(&self) -> (u32, u32) {
        let n = self.names.len().max(1) as u32;
        let side = (n * 90 + 320).clamp(480, 1600);
        (side, side - 120)
    }

    fn draw<DB: DrawingBackend>(
        &self,
        area: &DrawingArea<DB, Shift>,
        opts: &Options,
    ) -> Result<()> {
        let n = self.names.len();
        if n == 0 || self.matrix.len() != n || self.matrix.iter().any(|r| r.len() != n) {
            return Err(PlotError::SizeMismatch {
                field: "matrix",
                got: self.matrix.len(),
                expected: n,
            });
        }
        let title = opts.title_or("Correlation of the estimates");
        let body = frame::header(area, &title, opts.caption.as_deref())?;
        let (w, h) = body.dim_in_pixel();
        let label_w = 200i32;
        let top = 30i32;
        let cell = ((w as i32 - label_w - 30).min(h as i32 - top - 20) / n as i32).max(8);
        let label = frame::text(TICK_PX);
        for (i, name) in self.names.iter().enumerate() {
            let y = top + i as i32 * cell;
            body.draw(&Text::new(
                format!("[{i}] {name}"),
                (label_w - 8, y + cell / 2),
                label.clone().pos(Pos::new(HPos::Right, VPos::Center)),
            ))?;
            body.draw(&Text::new(
                format!("[{i}]"),
                (label_w + i as i32 * cell + cell / 2, top - 6),
                label.clone().pos(Pos::new(HPos::Center, VPos::Bottom)),
            ))?;
            for (j, v) in self.matrix[i].iter().enumerate() {
                let x = label_w + j as i32 * cell;
                body.draw(&Rectangle::new(
                    [(x, y), (x + cell, y + cell)],
                    diverging(*v).filled(),
                ))?;
                body.draw(&Rectangle::new(
                    [(x, y), (x + cell, y + cell)],
                    RGBColor(200, 200, 200).stroke_width(1),
                ))?;
                if cell >= 36 {
                    let ink = if v.abs() > 0.6 { WHITE } else { BLACK };
                    body.draw(&Text::new(
                        if v.is_finite() {
                            format!("{v:.2}")
                        } else {
                            "-".into()
                        },
                        (x + cell / 2, y + cell / 2),
                        label
                            .clone()
                            .color(&ink)
                            .pos(Pos::new(HPos::Center, VPos::Center)),
                    ))?;
                }
            }
        }
        Ok(())
    }
}

/// The optimisation trace: the cost and each estimate per iteration.
#[derive(Debug, Clone, Copy)]
pub struct TraceView<'a> {
    /// The estimates' names, the order of each step's values.
    pub names: &'a [String],
    /// The iterations.
    pub steps: &'a [TraceStep],
}

impl Figure for TraceView<'_> {
    fn default_size(&self) -> (u32, u32) {
        (1300, 620)
    }

    fn draw<DB: DrawingBackend>(
        &self,
        area: &DrawingArea<DB, Shift>,
        opts: &Options,
    ) -> Result<()> {
        let (Some(first), Some(last)) = (self.steps.first(), self.steps.last()) else {
            return Err(PlotError::NoData {
                what: "trace: no iteration",
            });
        };
        let it_hi = (last.iteration as f64).max(1.0);
        let title = opts.title_or("Optimisation trace (Levenberg-Marquardt)");
        let body = frame::header(area, &title, opts.caption.as_deref())?;
        let keys: Vec<Key> = (self.names.iter().enumerate())
            .map(|(i, n)| Key::new(n.clone(), style::category(i), KeyKind::Line(2)))
            .collect();
        let main = frame::legend_footer(&body, &keys)?;
        let (w, _) = main.dim_in_pixel();
        let (l, r) = main.split_horizontally(w / 2);
        let l = frame::panel_title(&l, "Residual RMS per axis")?;
        let rms: Vec<(f64, f64)> = (self.steps.iter())
            .filter(|s| s.rms > 0.0)
            .map(|s| (s.iteration as f64, (1e3 * s.rms).log10()))
            .collect();
        let lo = rms.iter().map(|p| p.1).fold(f64::INFINITY, f64::min);
        let hi = rms.iter().map(|p| p.1).fold(f64::NEG_INFINITY, f64::max);
        let (lo, hi) = if hi > lo {
            (lo, hi)
        } else {
            (lo - 0.5, lo + 0.5)
        };
        let mut c = frame::chart(
            &l,
            &frame::Axes {
                x: (0.0, it_hi),
                y: (lo - 0.05 * (hi - lo), hi + 0.05 * (hi - lo)),
                x_desc: "iteration",
                y_desc: "log10 RMS (mm)",
                equal: false,
                grid: true,
                ticks: (8, 8),
            },
        )?;
        frame::polyline(&mut c, rms.iter().copied(), BLACK.stroke_width(2), None)?;
        c.draw_series(rms.iter().map(|p| Circle::new(*p, 3, BLACK.filled())))?;
        // Each estimate's way to its final value, as a fraction of the
        // largest distance it went (1 at its farthest, 0 at the end).
        let r = frame::panel_title(&r, "Estimates: distance to the final value (relative)")?;
        let mut c = frame::chart(
            &r,
            &frame::Axes {
                x: (0.0, it_hi),
                y: (-1.05, 1.05),
                x_desc: "iteration",
                y_desc: "(value - final) / largest |value - final|",
                equal: false,
                grid: true,
                ticks: (8, 8),
            },
        )?;
        for k in 0..first.values.len().min(self.names.len()) {
            let end = last.values[k];
            let far = (self.steps.iter())
                .map(|s| (s.values[k] - end).abs())
                .fold(0.0, f64::max);
            let scale = if far > 0.0 { far } else { 1.0 };
            frame::polyline(
                &mut c,
                (self.steps.iter()).map(|s| (s.iteration as f64, (s.values[k] - end) / scale)),
                style::category(k).stroke_width(2),
                None,
            )?;
        }
        Ok(())
    }
}

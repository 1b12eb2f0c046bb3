//! Identification: recorded against fitted TCP paths.

use crate::error::{PlotError, Result};
use crate::frame::{self, cm, Key, KeyKind, Marker};
use crate::style;
use crate::{save, Figure, Options};
use hfm_core::identify::Fit;
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::Path;

/// One recording of [`fit_figure`].
#[derive(Debug, Clone, Copy)]
pub struct FitSeries<'a> {
    /// Legend label, e.g. the torque.
    pub label: &'a str,
    /// Sample times, s.
    pub t: &'a [f64],
    /// Recorded TCP positions (mocap frame), m; NaN where missing.
    pub recorded: &'a [[f64; 2]],
    /// The fitted model's positions at the same samples, m (`Fit::predicted`).
    pub fitted: &'a [[f64; 2]],
}

impl<'a> FitSeries<'a> {
    /// One series per recording of a fit: its samples beside `fit.predicted`.
    pub fn of_fit(
        recs: &'a [hfm_core::identify::Observation],
        fit: &'a Fit,
        labels: &'a [String],
    ) -> Vec<Self> {
        recs.iter()
            .zip(&fit.predicted)
            .zip(labels)
            .map(|((r, p), label)| FitSeries {
                label,
                t: &r.t,
                recorded: &r.xy,
                fitted: p,
            })
            .collect()
    }
}

/// The data of [`fit_figure`].
#[derive(Debug, Clone, Copy)]
pub struct FitView<'a> {
    /// The recordings.
    pub series: &'a [FitSeries<'a>],
}

/// The fitted parameters in one line for [`Options::caption`]: values with
/// standard errors (damping in N m s/rad, rotation in deg, offsets in mm,
/// onsets in s), the RMS residual and the iterations.
pub fn fit_caption(fit: &Fit) -> String {
    let mut parts: Vec<String> = fit
        .estimates
        .iter()
        .map(|e| {
            let n = e.name.as_str();
            if n.starts_with("damping_rate") {
                format!("{n} = {:.3e} ± {:.1e} N m s²/rad²", e.value, e.std_error)
            } else if n.starts_with("damping") {
                format!("{n} = {:.4e} ± {:.1e} N m s/rad", e.value, e.std_error)
            } else if n == "frame_rotation" {
                let (v, s) = (e.value.to_degrees(), e.std_error.to_degrees());
                format!("rotation = {} deg", pm(v, s))
            } else if n.starts_with("frame_") {
                format!("{n} = {} mm", pm(1e3 * e.value, 1e3 * e.std_error))
            } else if n.starts_with("onset") {
                format!("{n} = {} ms", pm(1e3 * e.value, 1e3 * e.std_error))
            } else {
                format!("{n} = {}", pm(e.value, e.std_error))
            }
        })
        .collect();
    parts.push(format!(
        "rms {:.3} mm per axis, {} iterations{}",
        1e3 * fit.rms,
        fit.iterations,
        if fit.converged {
            ""
        } else {
            " (not converged)"
        }
    ));
    parts.join(", ")
}

/// `value ± error` with the decimals the error supports (two significant digits of it).
fn pm(value: f64, err: f64) -> String {
    let d = if err.is_finite() && err > 0.0 {
        (1.0 - err.log10().floor()).clamp(0.0, 9.0) as usize
    } else {
        3
    };
    format!("{value:.d$} ± {err:.d$}")
}

fn check(s: &FitSeries) -> Result<()> {
    for (field, len) in [("recorded", s.recorded.len()), ("fitted", s.fitted.len())] {
        if len != s.t.len() {
            return Err(PlotError::SizeMismatch {
                field,
                got: len,
                expected: s.t.len(),
            });
        }
    }
    Ok(())
}

fn finite(p: [f64; 2]) -> bool {
    p[0].is_finite() && p[1].is_finite()
}

impl Figure for FitView<'_> {
    fn default_size(&self) -> (u32, u32) {
        (1440, 760)
    }

    fn draw<DB: DrawingBackend>(
        &self,
        area: &DrawingArea<DB, Shift>,
        opts: &Options,
    ) -> Result<()> {
        for s in self.series {
            check(s)?;
        }
        let all = || {
            self.series
                .iter()
                .flat_map(|s| s.recorded.iter().chain(s.fitted))
                .copied()
                .filter(|p| finite(*p))
                .map(|p| cm(p, opts.mirror))
        };
        if all().next().is_none() {
            return Err(PlotError::NoData {
                what: "fit_figure: no finite sample",
            });
        }
        let (mut x0, mut x1, mut y0, mut y1) = (
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::INFINITY,
            f64::NEG_INFINITY,
        );
        for (x, y) in all() {
            (x0, x1, y0, y1) = (x0.min(x), x1.max(x), y0.min(y), y1.max(y));
        }
        let pad = 0.06 * (x1 - x0).max(y1 - y0).max(1.0);
        let title = opts.title_or(format!(
            "Identification: {} recording{} against the fitted model",
            self.series.len(),
            if self.series.len() == 1 { "" } else { "s" }
        ));
        let body = frame::header(area, &title, opts.caption.as_deref())?;
        let res: Vec<Vec<(f64, f64)>> = self
            .series
            .iter()
            .map(|s| {
                (0..s.t.len())
                    .map(|k| {
                        let (a, b) = (s.recorded[k], s.fitted[k]);
                        (s.t[k], 1e3 * (a[0] - b[0]).hypot(a[1] - b[1]))
                    })
                    .collect()
            })
            .collect();
        let valid = || {
            res.iter()
                .flatten()
                .filter(|p| p.0.is_finite() && p.1.is_finite())
        };
        let t_lo = valid().map(|p| p.0).fold(f64::INFINITY, f64::min);
        let t_hi = valid().map(|p| p.0).fold(f64::NEG_INFINITY, f64::max);
        let e_hi = valid().map(|p| p.1).fold(0.0, f64::max);
        let (t_lo, t_hi) = if t_hi > t_lo {
            (t_lo, t_hi)
        } else {
            (0.0, 1.0)
        };
        // The RMS residual magnitude over every valid sample.
        let n = valid().count();
        let rms = (n > 0).then(|| (valid().map(|p| p.1 * p.1).sum::<f64>() / n as f64).sqrt());

        let mut keys: Vec<Key> = self
            .series
            .iter()
            .enumerate()
            .map(|(i, s)| {
                Key::new(
                    format!("recorded {}", s.label),
                    style::category(i).mix(0.6),
                    KeyKind::Marker(Marker::Dot(3)),
                )
            })
            .collect();
        keys.push(Key::new("fitted model", BLACK, KeyKind::Line(1)));
        if let Some(rms) = rms {
            keys.push(Key::new(
                format!("rms residual {rms:.2} mm"),
                BLACK,
                KeyKind::Dashed(2),
            ));
        }
        let main = frame::legend_footer(&body, &keys)?;
        let (w, mh) = main.dim_in_pixel();
        let (l, r) = main.split_horizontally(mh.min(w / 2));
        let l = frame::panel_title(&l, "TCP in the motion-capture frame")?;
        let mut c = frame::chart(
            &l,
            &frame::Axes {
                x: (x0 - pad, x1 + pad),
                y: (y0 - pad, y1 + pad),
                x_desc: "x (cm)",
                y_desc: "y (cm)",
                equal: true,
                grid: true,
                ticks: (9, 9),
            },
        )?;
        for (i, s) in self.series.iter().enumerate() {
            let color = style::category(i);
            // Thin the recorded dots to ~1500 per series: enough to see the scatter.
            let stride = (s.recorded.len() / 1500).max(1);
            c.draw_series(
                s.recorded
                    .iter()
                    .step_by(stride)
                    .filter(|p| finite(**p))
                    .map(|p| Circle::new(cm(*p, opts.mirror), 2, color.mix(0.5).filled())),
            )?;
            frame::polyline(
                &mut c,
                s.fitted.iter().map(|p| cm(*p, opts.mirror)),
                BLACK.stroke_width(1),
                None,
            )?;
        }

        let r = frame::panel_title(&r, "Residual |recorded - fitted|")?;
        let mut c = frame::chart(
            &r,
            &frame::Axes {
                x: (t_lo, t_hi),
                y: (0.0, (1.08 * e_hi).max(1e-3)),
                x_desc: "time t (s)",
                y_desc: "residual (mm)",
                equal: false,
                grid: true,
                ticks: (10, 8),
            },
        )?;
        for (i, v) in res.iter().enumerate() {
            frame::polyline(
                &mut c,
                v.iter().copied(),
                style::category(i).mix(0.8).stroke_width(1),
                None,
            )?;
        }
        if let Some(rms) = rms {
            frame::polyline(
                &mut c,
                [(t_lo, rms), (t_hi, rms)],
                BLACK.stroke_width(2),
                Some((8, 6)),
            )?;
        }
        Ok(())
    }
}

/// Identification: each recording's TCP (dots) against the fitted model
/// (line) in the motion-capture frame (cm, equal aspect), and the residual
/// magnitude (mm) over time (s).
pub fn fit_figure(out: impl AsRef<Path>, series: &[FitSeries], opts: &Options) -> Result<()> {
    save(&FitView { series }, out, opts)
}

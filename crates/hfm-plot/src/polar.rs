//! Figs. 6 and 7: paths in the r-phi plane, with Monte-Carlo bands.

use crate::error::{PlotError, Result};
use crate::frame::{self, Key, KeyKind};
use crate::paths::{check_radius, torque_label};
use crate::style;
use crate::{save, Figure, Options};
use hfm_core::analysis::CyclePath;
use hfm_core::control::montecarlo::Bands;
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use std::path::Path;

/// One curve of [`polar_figure`]: the TCP radius over the polar angle swept,
/// optionally with a band of +-spread around it.
#[derive(Debug, Clone, PartialEq)]
pub struct PolarSeries {
    /// Legend label.
    pub label: String,
    /// The torque, N m, if the series is one member of a family (colours the
    /// series by torque when every series has one).
    pub torque: Option<f64>,
    /// Polar angle swept in the direction of motion, rad (NaN breaks the curve).
    pub phi: Vec<f64>,
    /// Radius, m.
    pub r: Vec<f64>,
    /// Spread about the curve, m, one per sample (Monte-Carlo bands).
    pub spread: Option<Vec<f64>>,
}

impl PolarSeries {
    /// A traced path: its radius over `sign * phi` on its main forward
    /// sweep, labelled by its torque. The backward dip at the start (the
    /// TCP first swings against the motion, `sign * phi < 0`) is left out:
    /// clipped at 0 deg it showed as a stray fragment near the rim (issue 14).
    pub fn from_path(p: &CyclePath) -> Self {
        let s = p.sign();
        let i0 = main_sweep_start(&p.t, &p.phi, s);
        Self {
            label: torque_label(p.torque),
            torque: Some(p.torque),
            phi: p.phi[i0..].iter().map(|v| s * v).collect(),
            r: (i0..p.len()).map(|i| p.r(i)).collect(),
            spread: None,
        }
    }

    /// Monte-Carlo bands: the radius of the mean TCP over `|phi|`, with the
    /// spread (`sqrt(var x + var y)`, m) as the band's half-width.
    pub fn from_bands(label: impl Into<String>, torque: Option<f64>, b: &Bands) -> Self {
        Self {
            label: label.into(),
            torque,
            phi: b.phi.iter().map(|v| v.abs()).collect(),
            r: b.mean.iter().map(|m| m[0].hypot(m[1])).collect(),
            spread: Some(b.spread.clone()),
        }
    }
}

/// Where the main forward sweep of a path begins: the least `sign * phi`
/// in the first half of its time (as `CyclePath::profile_points` reads it).
pub(crate) fn main_sweep_start(t: &[f64], phi: &[f64], sign: f64) -> usize {
    let t_end = t.last().copied().unwrap_or(0.0);
    let half = t
        .partition_point(|&v| v <= 0.5 * t_end)
        .max(1)
        .min(phi.len());
    (0..half)
        .min_by(|&a, &b| (sign * phi[a]).total_cmp(&(sign * phi[b])))
        .unwrap_or(0)
}

/// The data of [`polar_figure`].
#[derive(Debug, Clone, Copy)]
pub struct PolarView<'a> {
    /// The curves.
    pub series: &'a [PolarSeries],
    /// Radius of the ideal workspace, m (the top of the r axis).
    pub radius: f64,
    /// End of the non-intersecting window, rad (a dashed marker; beyond it
    /// the family may cross, shaded).
    pub window_end: Option<f64>,
}

fn check(s: &PolarSeries) -> Result<()> {
    if s.phi.len() != s.r.len() {
        return Err(PlotError::SizeMismatch {
            field: "PolarSeries.r",
            got: s.r.len(),
            expected: s.phi.len(),
        });
    }
    if let Some(sp) = &s.spread {
        if sp.len() != s.phi.len() {
            return Err(PlotError::SizeMismatch {
                field: "PolarSeries.spread",
                got: sp.len(),
                expected: s.phi.len(),
            });
        }
    }
    Ok(())
}

impl Figure for PolarView<'_> {
    fn default_size(&self) -> (u32, u32) {
        (1240, 720)
    }

    fn draw<DB: DrawingBackend>(
        &self,
        area: &DrawingArea<DB, Shift>,
        opts: &Options,
    ) -> Result<()> {
        check_radius(self.radius)?;
        for s in self.series {
            check(s)?;
        }
        if !self.series.iter().any(|s| {
            s.phi
                .iter()
                .zip(&s.r)
                .filter(|(a, b)| a.is_finite() && b.is_finite())
                .count()
                > 1
        }) {
            return Err(PlotError::NoData {
                what: "polar_figure: no series with two finite samples",
            });
        }
        let banded = self.series.iter().any(|s| s.spread.is_some());
        let title = opts.title_or(if banded {
            "TCP radius over the polar angle swept, mean ± spread"
        } else {
            "TCP radius over the polar angle swept"
        });
        let body = frame::header(area, &title, opts.caption.as_deref())?;
        let (w, _) = body.dim_in_pixel();
        let (left, right) = body.split_horizontally(w.saturating_sub(250));
        let r_cm = 100.0 * self.radius;
        let ytop = r_cm * 1.03;
        // From a little below the least radius on the window 0..360 deg (the
        // chain never folds onto the axis in a first cycle; 0 if it does).
        let r_min = self
            .series
            .iter()
            .flat_map(|s| {
                s.phi
                    .iter()
                    .zip(&s.r)
                    .enumerate()
                    .filter_map(|(k, (a, r))| {
                        let sp = s.spread.as_ref().map_or(0.0, |v| v[k]);
                        (a.is_finite() && r.is_finite() && *a >= 0.0 && *a <= std::f64::consts::TAU)
                            .then_some(100.0 * (r - sp.max(0.0)))
                    })
            })
            .fold(f64::INFINITY, f64::min);
        let step = frame::nice_step(r_cm, 6.0);
        let ybot = ((r_min - 0.04 * r_cm) / step).floor().max(0.0) * step;
        let mut c = frame::deg_chart(
            &left,
            (0.0, 360.0),
            30.0,
            (ybot, ytop),
            "polar angle swept φ (deg)",
            "TCP radius r (cm)",
        )?;
        if let Some(we) = self.window_end.map(f64::to_degrees) {
            if we.is_finite() && we < 360.0 {
                c.draw_series(std::iter::once(Rectangle::new(
                    [(we.max(0.0), ybot), (360.0, ytop)],
                    BLACK.mix(0.05).filled(),
                )))?;
            }
        }
        // The rim: r = R.
        frame::polyline(
            &mut c,
            [(0.0, r_cm), (360.0, r_cm)],
            style::RIM.stroke_width(1),
            Some((6, 5)),
        )?;
        let torques: Option<Vec<f64>> = self.series.iter().map(|s| s.torque).collect();
        let color = |i: usize| -> RGBColor {
            match &torques {
                Some(t) if t.len() > 1 => {
                    let (lo, hi) = t
                        .iter()
                        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
                            (a.min(*v), b.max(*v))
                        });
                    style::sequential(if hi > lo {
                        (t[i] - lo) / (hi - lo)
                    } else {
                        0.5
                    })
                }
                _ => style::category(i),
            }
        };
        let pt = |s: &PolarSeries, k: usize| (s.phi[k].to_degrees(), 100.0 * s.r[k]);
        // Bands first, under every curve.
        for (i, s) in self.series.iter().enumerate() {
            let Some(sp) = &s.spread else { continue };
            let ok = |k: usize| s.phi[k].is_finite() && s.r[k].is_finite() && sp[k].is_finite();
            let mut k = 0;
            while k < s.phi.len() {
                if !ok(k) {
                    k += 1;
                    continue;
                }
                let a = k;
                while k < s.phi.len() && ok(k) {
                    k += 1;
                }
                let clampy = |v: f64| v.clamp(ybot, ytop);
                let mut poly: Vec<(f64, f64)> = (a..k)
                    .map(|j| {
                        (
                            pt(s, j).0.clamp(0.0, 360.0),
                            clampy(100.0 * (s.r[j] + sp[j])),
                        )
                    })
                    .collect();
                poly.extend((a..k).rev().map(|j| {
                    (
                        pt(s, j).0.clamp(0.0, 360.0),
                        clampy(100.0 * (s.r[j] - sp[j])),
                    )
                }));
                c.draw_series(std::iter::once(Polygon::new(
                    poly,
                    color(i).mix(0.35).filled(),
                )))?;
            }
        }
        // A negative torque's curve is the mirror image of the positive
        // one's (the chain's symmetry from a straight start): it lies on
        // it, so it is drawn dashed, after the solid ones, to show both.
        let negative = |s: &PolarSeries| s.torque.is_some_and(|t| t < 0.0);
        for pass_negative in [false, true] {
            for (i, s) in self.series.iter().enumerate() {
                if negative(s) != pass_negative {
                    continue;
                }
                frame::polyline(
                    &mut c,
                    (0..s.phi.len()).map(|k| pt(s, k)),
                    color(i).stroke_width(if s.spread.is_some() { 1 } else { 2 }),
                    pass_negative.then_some((6, 4)),
                )?;
            }
        }
        let mut keys: Vec<Key> = self
            .series
            .iter()
            .enumerate()
            .map(|(i, s)| {
                let kind = if negative(s) {
                    KeyKind::Dashed(3)
                } else {
                    KeyKind::Line(3)
                };
                Key::new(s.label.clone(), color(i), kind)
            })
            .collect();
        let mut extra = vec![Key::new(
            format!("rim r = R = {} cm", frame::tick(&r_cm)),
            style::RIM,
            KeyKind::Dashed(1),
        )];
        if banded {
            extra.push(Key::new("± spread", BLACK.mix(0.3), KeyKind::Band));
        }
        if let Some(we) = self.window_end.map(f64::to_degrees) {
            if we.is_finite() && we < 360.0 {
                frame::polyline(
                    &mut c,
                    [(we, ybot), (we, ytop)],
                    BLACK.stroke_width(2),
                    Some((8, 6)),
                )?;
                let (anchor, dx) = if we > 300.0 {
                    (HPos::Right, -4.0)
                } else {
                    (HPos::Left, 4.0)
                };
                c.draw_series(std::iter::once(Text::new(
                    format!("non-intersecting up to {we:.0}°"),
                    (we + dx, ybot + 0.03 * (ytop - ybot)),
                    frame::text(style::LEGEND_PX).pos(Pos::new(anchor, VPos::Bottom)),
                )))?;
                extra.push(Key::new(
                    format!("window end {we:.0}°"),
                    BLACK,
                    KeyKind::Dashed(2),
                ));
                extra.push(Key::new("paths may cross", BLACK.mix(0.1), KeyKind::Band));
            }
        }
        let heading = if torques.is_some() {
            "torque"
        } else {
            "series"
        };
        let y = frame::legend(&right, Some(heading), &keys, 14)?;
        keys.clear();
        frame::legend(&right, None, &extra, y + 10)?;
        Ok(())
    }
}

/// Figs. 6/7: the TCP radius (cm) over the polar angle swept (deg, 0 to
/// 360) per series, with a shaded +-spread band where given, the rim, and a
/// dashed marker at the end of the non-intersecting window (`window_end`,
/// rad) with the region beyond it shaded.
pub fn polar_figure(
    out: impl AsRef<Path>,
    series: &[PolarSeries],
    radius: f64,
    window_end: Option<f64>,
    opts: &Options,
) -> Result<()> {
    save(
        &PolarView {
            series,
            radius,
            window_end,
        },
        out,
        opts,
    )
}

//! Fig. 3: first-cycle TCP paths of constant torques.

use crate::error::{PlotError, Result};
use crate::frame::{self, cm, Key, KeyKind, Marker};
use crate::style::{self, RIM, START};
use crate::{save, Figure, Options};
use hfm_core::analysis::CyclePath;
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::Path;

/// Most paths that get a legend row each; more get a colour bar.
const LEGEND_ROWS: usize = 12;

/// The data of [`paths_figure`].
#[derive(Debug, Clone, Copy)]
pub struct PathsView<'a> {
    /// The paths (any order; coloured by torque).
    pub paths: &'a [CyclePath],
    /// Radius of the ideal workspace, `sum L_k`, m.
    pub radius: f64,
}

/// A torque for a label, N m.
pub(crate) fn torque_label(t: f64) -> String {
    let s = if t.abs() >= 0.01 || t == 0.0 {
        frame::tick(&((t * 1e4).round() / 1e4))
    } else {
        format!("{t:.1e}")
    };
    format!("{s} N m")
}

/// The distinct first points of `paths`, m.
pub(crate) fn starts(paths: &[CyclePath]) -> Vec<[f64; 2]> {
    let mut out: Vec<[f64; 2]> = Vec::new();
    for p in paths.iter().filter(|p| !p.is_empty()) {
        let s = [p.x[0], p.y[0]];
        if !out.iter().any(|q| (q[0] - s[0]).hypot(q[1] - s[1]) < 1e-9) {
            out.push(s);
        }
    }
    out
}

impl Figure for PathsView<'_> {
    fn default_size(&self) -> (u32, u32) {
        (1040, 860)
    }

    fn draw<DB: DrawingBackend>(
        &self,
        area: &DrawingArea<DB, Shift>,
        opts: &Options,
    ) -> Result<()> {
        let paths: Vec<&CyclePath> = self.paths.iter().filter(|p| p.len() > 1).collect();
        if paths.is_empty() {
            return Err(PlotError::NoData {
                what: "paths_figure: no path with two or more samples",
            });
        }
        check_radius(self.radius)?;
        let (lo, hi) = paths
            .iter()
            .map(|p| p.torque)
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), t| {
                (a.min(t), b.max(t))
            });
        let unit = |t: f64| if hi > lo { (t - lo) / (hi - lo) } else { 0.5 };
        let title = opts.title_or(format!(
            "First-cycle TCP paths, {} constant torque{} from {} to {}",
            paths.len(),
            if paths.len() == 1 { "" } else { "s" },
            torque_label(lo),
            torque_label(hi)
        ));
        let body = frame::header(area, &title, opts.caption.as_deref())?;
        let (w, _) = body.dim_in_pixel();
        let (left, right) = body.split_horizontally(w.saturating_sub(250));
        let mut c = frame::disk_chart(&left, self.radius, true)?;
        let r_cm = 100.0 * self.radius;
        let mut order = paths.clone();
        order.sort_by(|a, b| a.torque.total_cmp(&b.torque));
        for p in &order {
            let color = style::sequential(unit(p.torque));
            let pts: Vec<(f64, f64)> = (0..p.len())
                .map(|i| cm([p.x[i], p.y[i]], opts.mirror))
                .collect();
            frame::polyline(&mut c, pts.iter().copied(), color.stroke_width(2), None)?;
            frame::arrows(&mut c, &pts, &[0.12, 0.5], 0.022 * r_cm, color.to_rgba())?;
        }
        frame::pegs(&mut c, &opts.pegs, opts.mirror)?;
        frame::motor_axis(&mut c)?;
        for s in starts(self.paths) {
            frame::mark(&mut c, cm(s, opts.mirror), Marker::Start, START.to_rgba())?;
        }
        let mut keys = vec![
            Key::new(
                format!("ideal workspace, R = {} cm", frame::tick(&r_cm)),
                RIM,
                KeyKind::Line(2),
            ),
            Key::new("start", START, KeyKind::Marker(Marker::Start)),
            Key::new("motor axis", BLACK, KeyKind::Motor),
        ];
        if !opts.pegs.is_empty() {
            keys.push(Key::new("peg", style::PEG, KeyKind::Cells));
        }
        let y = frame::legend(&right, None, &keys, 14)?;
        keys.clear();
        if order.len() <= LEGEND_ROWS {
            for p in &order {
                let mut label = torque_label(p.torque);
                if !p.completed {
                    label.push_str(" (cut)");
                }
                keys.push(Key::new(
                    label,
                    style::sequential(unit(p.torque)),
                    KeyKind::Line(3),
                ));
            }
            frame::legend(&right, Some("torque"), &keys, y + 10)?;
        } else {
            let (_, h) = right.dim_in_pixel();
            let (_, bar) = right.split_vertically((y + 16).min(h as i32 / 2));
            frame::colorbar(&bar, lo, hi, "torque (N m)", style::sequential)?;
        }
        Ok(())
    }
}

pub(crate) fn check_radius(r: f64) -> Result<()> {
    if r.is_finite() && r > 0.0 {
        Ok(())
    } else {
        Err(PlotError::InvalidOption {
            field: "radius",
            value: r,
            requirement: "must be positive (m)",
        })
    }
}

/// Fig. 3: the first-cycle TCP paths of constant torques in the
/// ideal-workspace disk (radius `radius` m), coloured by torque (a legend in
/// N m up to 12 paths, a colour bar beyond), with the rim, the motor axis,
/// the start point and direction arrows. Axes in cm, equal aspect.
pub fn paths_figure(
    out: impl AsRef<Path>,
    paths: &[CyclePath],
    radius: f64,
    opts: &Options,
) -> Result<()> {
    save(&PathsView { paths, radius }, out, opts)
}

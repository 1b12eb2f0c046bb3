//! A torque plan (issue 18): its TCP path in the disk beside its torque
//! over time, the passage through the target marked on both.

use crate::error::{PlotError, Result};
use crate::frame::{self, cm, Key, KeyKind, Marker};
use crate::paths::{check_radius, torque_label};
use crate::style::{RIM, START, TARGET};
use crate::{save, Figure, Options};
use hfm_core::analysis::plan::TorquePlan;
use hfm_core::analysis::CyclePath;
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::Path;

/// The path's and the torque's colour.
const PLAN: RGBColor = RGBColor(31, 119, 180);

/// The data of [`plan_figure`].
#[derive(Debug, Clone, Copy)]
pub struct PlanView<'a> {
    /// The plan.
    pub plan: &'a TorquePlan,
    /// Its TCP path (`analysis::plan::plan_path`).
    pub path: &'a CyclePath,
    /// The target, m.
    pub target: Option<[f64; 2]>,
    /// When the path passes the target, s.
    pub passage_time: Option<f64>,
    /// Radius of the ideal workspace, m.
    pub radius: f64,
}

impl PlanView<'_> {
    fn disk<DB: DrawingBackend>(
        &self,
        area: &DrawingArea<DB, Shift>,
        opts: &Options,
    ) -> Result<()> {
        let mut c = frame::disk_chart(area, self.radius, true)?;
        let p = self.path;
        let pts: Vec<(f64, f64)> = (0..p.len())
            .map(|i| cm([p.x[i], p.y[i]], opts.mirror))
            .collect();
        frame::polyline(&mut c, pts.iter().copied(), PLAN.stroke_width(3), None)?;
        frame::arrows(
            &mut c,
            &pts,
            &[0.15, 0.5, 0.85],
            0.022 * 100.0 * self.radius,
            PLAN.to_rgba(),
        )?;
        // The switches along the path.
        for s in &self.plan.segments[1..] {
            let q = p.at_time(s.start);
            frame::mark(&mut c, cm(q, opts.mirror), Marker::Dot(6), BLACK.to_rgba())?;
        }
        frame::pegs(&mut c, &opts.pegs, opts.mirror)?;
        frame::motor_axis(&mut c)?;
        frame::mark(&mut c, pts[0], Marker::Start, START.to_rgba())?;
        if let Some(t) = self.target {
            frame::mark(&mut c, cm(t, opts.mirror), Marker::Target, TARGET.to_rgba())?;
        }
        Ok(())
    }

    fn torque<DB: DrawingBackend>(&self, area: &DrawingArea<DB, Shift>) -> Result<()> {
        let area = frame::panel_title(area, "Motor torque")?;
        let t_end = self.path.end_time().max(1e-3);
        let mut stairs = Vec::new();
        for s in &self.plan.segments {
            stairs.push((s.start, s.torque));
            stairs.push((s.end.min(t_end), s.torque));
        }
        if let Some(last) = self.plan.segments.last().filter(|s| s.end < t_end) {
            stairs.push((t_end, last.torque));
        }
        let (lo, hi) = stairs
            .iter()
            .fold((0.0f64, 0.0f64), |(a, b), p| (a.min(p.1), b.max(p.1)));
        let mut c = frame::torque_chart(&area, t_end, (lo, hi), 0.1)?;
        let pad = 0.1 * (hi - lo).max(1e-3);
        frame::polyline(
            &mut c,
            [(0.0, 0.0), (t_end, 0.0)],
            BLACK.stroke_width(1),
            None,
        )?;
        frame::polyline(&mut c, stairs, PLAN.stroke_width(3), None)?;
        if let Some(t) = self.passage_time {
            frame::polyline(
                &mut c,
                [(t, lo - pad), (t, hi + pad)],
                TARGET.stroke_width(2),
                Some((7, 6)),
            )?;
        }
        Ok(())
    }
}

impl Figure for PlanView<'_> {
    fn default_size(&self) -> (u32, u32) {
        (1560, 860)
    }

    fn draw<DB: DrawingBackend>(
        &self,
        area: &DrawingArea<DB, Shift>,
        opts: &Options,
    ) -> Result<()> {
        check_radius(self.radius)?;
        if self.path.len() < 2 || self.plan.segments.is_empty() {
            return Err(PlotError::NoData {
                what: "plan_figure: a plan and a path of two samples at least",
            });
        }
        let torques: Vec<String> = self
            .plan
            .segments
            .iter()
            .map(|s| torque_label(s.torque))
            .collect();
        let mut title = format!("Torque plan {}", torques.join(" then "));
        if let Some(t) = self.target {
            title.push_str(&frame::target_title(t));
        }
        let title = opts.title_or(title);
        let body = frame::header(area, &title, opts.caption.as_deref())?;
        let mut keys = vec![
            Key::new("TCP path / torque", PLAN, KeyKind::Line(3)),
            Key::new("switch", BLACK, KeyKind::Marker(Marker::Dot(6))),
        ];
        if self.target.is_some() {
            keys.push(Key::new("target", TARGET, KeyKind::Marker(Marker::Target)));
        }
        if self.passage_time.is_some() {
            keys.push(Key::new("passage", TARGET, KeyKind::Dashed(2)));
        }
        keys.push(Key::new("start", START, KeyKind::Marker(Marker::Start)));
        keys.push(Key::new("ideal workspace", RIM, KeyKind::Line(2)));
        keys.push(Key::new("motor axis", BLACK, KeyKind::Motor));
        if !opts.pegs.is_empty() {
            keys.push(Key::new("peg", crate::style::PEG, KeyKind::Cells));
        }
        let main = frame::legend_footer(&body, &keys)?;
        let (w, mh) = main.dim_in_pixel();
        let (l, r) = main.split_horizontally(mh.min(w / 2));
        self.disk(&l, opts)?;
        self.torque(&r)
    }
}

/// A torque plan: its TCP path in the ideal-workspace disk (cm, equal
/// aspect; the switches marked, the target if given) beside its torque
/// (N m) over time (s), the passage time dashed.
pub fn plan_figure(out: impl AsRef<Path>, view: &PlanView, opts: &Options) -> Result<()> {
    save(view, out, opts)
}

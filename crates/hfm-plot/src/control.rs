//! Fig. 8: the closed loop against its desired path.

use crate::error::{PlotError, Result};
use crate::frame::{self, cm, Key, KeyKind, Marker};
use crate::paths::{check_radius, torque_label};
use crate::style::{RIM, START, TARGET};
use crate::{save, Figure, Options};
use hfm_core::analysis::CyclePath;
use hfm_core::control::{LoopRecord, Tick};
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::Path;

/// Closed-loop colour.
const CLOSED: RGBColor = RGBColor(31, 119, 180);
/// Open-loop colour.
const OPEN: RGBColor = RGBColor(255, 127, 14);
/// Step of the desired-radius table, rad.
const PROFILE_STEP: f64 = 0.25 * std::f64::consts::PI / 180.0;

/// The data of [`control_figure`].
#[derive(Debug, Clone, Copy)]
pub struct ControlView<'a> {
    /// The closed-loop run (its `path` if recorded, else the ticks' TCPs).
    pub closed: &'a LoopRecord,
    /// The open-loop run on the same plant, for comparison.
    pub open: Option<&'a LoopRecord>,
    /// The desired path (nominal chain, desired torque).
    pub desired: &'a CyclePath,
    /// The target point, m.
    pub target: Option<[f64; 2]>,
    /// Radius of the ideal workspace, m.
    pub radius: f64,
    /// Add the second panel: radial error over the polar angle and torque over time.
    pub details: bool,
}

/// The TCP positions of a run, m.
fn tcp_path(rec: &LoopRecord) -> Vec<[f64; 2]> {
    match &rec.path {
        Some(p) => (0..p.len()).map(|i| [p.x[i], p.y[i]]).collect(),
        None => rec.ticks.iter().map(|t| t.tcp).collect(),
    }
}

/// The desired radius at the polar angle swept `a` (rad, in the direction
/// of motion), linear in a table of first passages; NaN outside it.
struct DesiredRadius {
    table: Vec<f64>,
}

impl DesiredRadius {
    fn new(desired: &CyclePath) -> Self {
        Self {
            table: desired.radius_profile(PROFILE_STEP),
        }
    }
    fn at(&self, a: f64) -> f64 {
        let x = a / PROFILE_STEP;
        if self.table.len() < 2 || x.is_nan() || x < 0.0 || x > (self.table.len() - 1) as f64 {
            return f64::NAN;
        }
        let i = (x.floor() as usize).min(self.table.len().saturating_sub(2));
        let w = x - i as f64;
        self.table[i] + w * (self.table[i + 1] - self.table[i])
    }
}

/// Radial error (mm) over the polar angle (deg) of the ticks: the plant's
/// true radius minus the desired radius at its true polar angle, on the
/// main forward sweep only (from the least `sign * phi` in the first half
/// of the run, as `CyclePath::profile_points` reads the desired path; before
/// it the TCP dips backwards and the radii belong to different branches).
fn radial_error(ticks: &[Tick], rd: &DesiredRadius, sign: f64) -> Vec<(f64, f64)> {
    let t_end = ticks.last().map_or(0.0, |t| t.t);
    let half = ticks.partition_point(|t| t.t <= 0.5 * t_end).max(1);
    let i0 = (0..half.min(ticks.len()))
        .min_by(|&a, &b| (sign * ticks[a].phi).total_cmp(&(sign * ticks[b].phi)))
        .unwrap_or(0);
    ticks[i0..]
        .iter()
        .map(|t| {
            let a = sign * t.phi;
            (a.to_degrees(), 1e3 * (t.r - rd.at(a)))
        })
        .collect()
}

/// Whether the applied torque differs from the command anywhere (noise):
/// only then is it a line of its own.
fn shows_applied(rec: &LoopRecord) -> bool {
    rec.ticks
        .iter()
        .any(|t| t.applied.is_finite() && t.applied != t.command)
}

fn span(vals: impl Iterator<Item = f64>) -> Option<(f64, f64)> {
    let (lo, hi) = vals
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
            (a.min(v), b.max(v))
        });
    (lo <= hi).then_some((lo, hi))
}

impl ControlView<'_> {
    fn disk<DB: DrawingBackend>(
        &self,
        area: &DrawingArea<DB, Shift>,
        opts: &Options,
    ) -> Result<()> {
        let mut c = frame::disk_chart(area, self.radius, true)?;
        let pts =
            |v: &[[f64; 2]]| -> Vec<(f64, f64)> { v.iter().map(|p| cm(*p, opts.mirror)).collect() };
        let desired: Vec<[f64; 2]> = (0..self.desired.len())
            .map(|i| [self.desired.x[i], self.desired.y[i]])
            .collect();
        if let Some(open) = self.open {
            frame::polyline(&mut c, pts(&tcp_path(open)), OPEN.stroke_width(2), None)?;
        }
        let closed = pts(&tcp_path(self.closed));
        frame::polyline(&mut c, closed.iter().copied(), CLOSED.stroke_width(3), None)?;
        frame::arrows(
            &mut c,
            &closed,
            &[0.1, 0.45],
            0.022 * 100.0 * self.radius,
            CLOSED.to_rgba(),
        )?;
        frame::polyline(&mut c, pts(&desired), BLACK.stroke_width(2), Some((7, 6)))?;
        frame::pegs(&mut c, &opts.pegs, opts.mirror)?;
        frame::motor_axis(&mut c)?;
        if let Some(&p0) = desired.first() {
            frame::mark(&mut c, cm(p0, opts.mirror), Marker::Start, START.to_rgba())?;
        }
        if let Some(t) = self.target {
            frame::mark(&mut c, cm(t, opts.mirror), Marker::Target, TARGET.to_rgba())?;
        }
        Ok(())
    }

    fn details<DB: DrawingBackend>(&self, area: &DrawingArea<DB, Shift>) -> Result<()> {
        let (top, bottom) = {
            let (_, h) = area.dim_in_pixel();
            let (top, rest) = area.split_vertically(h / 2);
            (top, rest.margin(14, 0, 0, 0))
        };
        let sign = self.desired.sign();
        let rd = DesiredRadius::new(self.desired);
        let closed = radial_error(&self.closed.ticks, &rd, sign);
        let open = self.open.map(|o| radial_error(&o.ticks, &rd, sign));
        let e = span(
            closed
                .iter()
                .chain(open.iter().flatten())
                .filter(|p| p.0 >= 0.0 && p.0 <= 360.0)
                .map(|p| p.1.abs()),
        )
        .map_or(1.0, |(_, hi)| (1.1 * hi).max(0.1));
        let top = frame::panel_title(&top, "Radial error r - r_desired")?;
        let mut c = frame::deg_chart(
            &top,
            (0.0, 360.0),
            30.0,
            (-e, e),
            "polar angle swept φ (deg)",
            "radial error (mm)",
        )?;
        frame::polyline(
            &mut c,
            [(0.0, 0.0), (360.0, 0.0)],
            BLACK.stroke_width(1),
            None,
        )?;
        if let Some(o) = &open {
            frame::polyline(&mut c, o.iter().copied(), OPEN.stroke_width(2), None)?;
        }
        frame::polyline(&mut c, closed.iter().copied(), CLOSED.stroke_width(2), None)?;

        let bottom = frame::panel_title(&bottom, "Motor torque")?;
        let stairs = |ticks: &[Tick], f: fn(&Tick) -> f64| -> Vec<(f64, f64)> {
            let mut v = Vec::with_capacity(2 * ticks.len());
            for w in ticks.windows(2) {
                v.push((w[0].t, f(&w[0])));
                v.push((w[1].t, f(&w[0])));
            }
            v
        };
        let applied = stairs(&self.closed.ticks, |t| t.applied);
        let command = stairs(&self.closed.ticks, |t| t.command);
        let open_cmd = self.open.map(|o| stairs(&o.ticks, |t| t.command));
        let t_end = span(
            self.closed
                .ticks
                .iter()
                .chain(self.open.iter().flat_map(|o| o.ticks.iter()))
                .map(|t| t.t),
        )
        .map_or(1.0, |(_, hi)| hi.max(1e-3));
        let (lo, hi) = span(
            applied
                .iter()
                .chain(&command)
                .chain(open_cmd.iter().flatten())
                .map(|p| p.1),
        )
        .unwrap_or((0.0, 1.0));
        let mut c = frame::torque_chart(&bottom, t_end, (lo, hi), 0.08)?;
        if let Some(o) = &open_cmd {
            frame::polyline(&mut c, o.iter().copied(), OPEN.stroke_width(2), None)?;
        }
        if shows_applied(self.closed) {
            frame::polyline(
                &mut c,
                applied.iter().copied(),
                CLOSED.mix(0.3).stroke_width(1),
                None,
            )?;
        }
        frame::polyline(
            &mut c,
            command.iter().copied(),
            CLOSED.stroke_width(2),
            None,
        )?;
        Ok(())
    }
}

impl Figure for ControlView<'_> {
    fn default_size(&self) -> (u32, u32) {
        if self.details {
            (1560, 860)
        } else {
            (860, 900)
        }
    }

    fn draw<DB: DrawingBackend>(
        &self,
        area: &DrawingArea<DB, Shift>,
        opts: &Options,
    ) -> Result<()> {
        check_radius(self.radius)?;
        if self.desired.len() < 2 || tcp_path(self.closed).len() < 2 {
            return Err(PlotError::NoData {
                what: "control_figure: the desired path and the closed loop need two samples each",
            });
        }
        let tau0 = self
            .closed
            .path
            .as_ref()
            .map(|p| p.torque)
            .or_else(|| self.open.and_then(|o| o.ticks.first().map(|t| t.command)));
        let mut title = format!(
            "Closed loop vs desired path ({})",
            torque_label(self.desired.torque)
        );
        if let Some(t) = tau0 {
            title.push_str(&format!(", feed-forward {}", torque_label(t)));
        }
        if let Some(t) = self.target {
            title.push_str(&frame::target_title(t));
        }
        let title = opts.title_or(title);
        let body = frame::header(area, &title, opts.caption.as_deref())?;
        let mut keys = vec![
            Key::new("desired", BLACK, KeyKind::Dashed(2)),
            Key::new("closed loop", CLOSED, KeyKind::Line(3)),
        ];
        if self.open.is_some() {
            keys.push(Key::new("open loop", OPEN, KeyKind::Line(2)));
        }
        // Only what is drawn (issue 14: a log without a separate applied
        // torque listed a line hidden under the command).
        if self.details && shows_applied(self.closed) {
            keys.push(Key::new(
                "applied (noisy)",
                CLOSED.mix(0.3),
                KeyKind::Line(1),
            ));
        }
        if self.target.is_some() {
            keys.push(Key::new("target", TARGET, KeyKind::Marker(Marker::Target)));
        }
        keys.push(Key::new("start", START, KeyKind::Marker(Marker::Start)));
        keys.push(Key::new("ideal workspace", RIM, KeyKind::Line(2)));
        keys.push(Key::new("motor axis", BLACK, KeyKind::Motor));
        if !opts.pegs.is_empty() {
            keys.push(Key::new("peg", crate::style::PEG, KeyKind::Cells));
        }
        let main = frame::legend_footer(&body, &keys)?;
        if self.details {
            let (w, mh) = main.dim_in_pixel();
            let (l, r) = main.split_horizontally(mh.min(w / 2));
            self.disk(&l, opts)?;
            self.details(&r)?;
        } else {
            self.disk(&main, opts)?;
        }
        Ok(())
    }
}

/// Fig. 8: the closed loop's TCP path (solid) against the desired path
/// (dashed), the open loop if given, the target and the start, in the
/// ideal-workspace disk (cm, equal aspect); with `details`, a second panel:
/// the radial error (mm) over the polar angle swept (deg) and the torque
/// (N m) over time (s).
pub fn control_figure(out: impl AsRef<Path>, view: &ControlView, opts: &Options) -> Result<()> {
    save(view, out, opts)
}

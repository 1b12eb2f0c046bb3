//! What `hfm reach` reports: the JSON document (stdout) and the human
//! summary (stderr).

use crate::args::num;
use crate::common::{ModelJson, StartJson};
use hfm_core::analysis::verify::Verification;
use hfm_core::analysis::{Nearest, ReachResult, ReachRun, Solution};
use serde::Serialize;

#[derive(Debug, Clone, Serialize)]
pub(super) struct SolutionJson {
    pub(super) start: usize,
    pub(super) torque: f64,
    pub(super) time: f64,
    pub(super) phi: f64,
    pub(super) phi_deg: f64,
    pub(super) radial_miss: f64,
}

impl From<&Solution> for SolutionJson {
    fn from(s: &Solution) -> Self {
        Self {
            start: s.start,
            torque: s.torque,
            time: s.time,
            phi: s.phi,
            phi_deg: s.phi.to_degrees(),
            radial_miss: s.distance,
        }
    }
}

#[derive(Debug, Clone, Serialize)]
pub(super) struct NearestJson {
    pub(super) start: usize,
    /// `null`: a point of the rim of the ideal workspace.
    pub(super) torque: Option<f64>,
    pub(super) point: [f64; 2],
    pub(super) distance: f64,
}

#[derive(Debug, Clone, Serialize)]
pub(super) struct UnreachableJson {
    pub(super) reason: String,
    pub(super) nearest: Option<NearestJson>,
}

#[derive(Debug, Clone, Serialize)]
pub(super) struct TargetJson {
    pub(super) x: f64,
    pub(super) y: f64,
    pub(super) r: f64,
    /// Polar angle from -y, counter-clockwise, in [0, 360).
    pub(super) angle_deg: f64,
}

#[derive(Debug, Clone, Serialize)]
pub(super) struct Parameters {
    #[serde(flatten)]
    pub(super) model: ModelJson,
    pub(super) starts: Vec<StartJson>,
    pub(super) torque_range: [f64; 2],
    pub(super) prefer: &'static str,
    pub(super) bracket_count: usize,
    pub(super) tolerance: f64,
    pub(super) max_duration: f64,
}

/// The answer for one target.
#[derive(Debug, Clone, Serialize)]
pub(super) struct Answer {
    pub(super) target: TargetJson,
    pub(super) reachable: bool,
    pub(super) solutions: Vec<SolutionJson>,
    /// Index into `solutions`.
    pub(super) chosen_index: Option<usize>,
    pub(super) chosen: Option<SolutionJson>,
    pub(super) verify: Option<Verification>,
    pub(super) unreachable: Option<UnreachableJson>,
}

impl Answer {
    /// The answer of `run` for `[x, y]` (m).
    pub(super) fn of([x, y]: [f64; 2], run: &ReachRun) -> Self {
        let unreachable = match &run.result {
            ReachResult::Reached(_) => None,
            ReachResult::Unreachable { reason, nearest } => Some(UnreachableJson {
                reason: reason.clone(),
                nearest: nearest.as_ref().map(nearest_json),
            }),
        };
        Answer {
            target: TargetJson {
                x,
                y,
                r: x.hypot(y),
                angle_deg: x.atan2(-y).rem_euclid(std::f64::consts::TAU).to_degrees(),
            },
            reachable: unreachable.is_none(),
            solutions: run.solutions().iter().map(SolutionJson::from).collect(),
            chosen_index: run.chosen,
            chosen: run.chosen_solution().map(SolutionJson::from),
            verify: run.verification.clone(),
            unreachable,
        }
    }
}

#[derive(Debug, Clone, Serialize)]
pub(super) struct Report {
    pub(super) version: &'static str,
    pub(super) command: &'static str,
    #[serde(flatten)]
    pub(super) answer: Answer,
    pub(super) parameters: Parameters,
    pub(super) output: Option<String>,
    pub(super) wall_time: f64,
}

pub(super) fn nearest_json(n: &Nearest) -> NearestJson {
    NearestJson {
        start: n.start,
        torque: (n.torque != 0.0).then_some(n.torque),
        point: n.point,
        distance: n.distance,
    }
}

/// The solutions, the chosen one starred, and the check.
pub(super) fn human(report: &Report) -> String {
    let (r, t) = (&report.answer, &report.answer.target);
    let mut out = format!(
        "target ({}, {}) m: r = {:.5} m at {:.2} deg; {} solution(s) in {:.2} s\n",
        num(t.x),
        num(t.y),
        t.r,
        t.angle_deg,
        r.solutions.len(),
        report.wall_time
    );
    out.push_str(&format!(
        "  {:>1} {:>5} {:>14} {:>10} {:>10} {:>11}\n",
        "", "start", "torque N m", "time s", "phi deg", "miss m"
    ));
    for (i, s) in r.solutions.iter().enumerate() {
        out.push_str(&format!(
            "  {:>1} {:>5} {:>14.8} {:>10.5} {:>10.3} {:>11.3e}\n",
            if Some(i) == r.chosen_index { "*" } else { "" },
            s.start,
            s.torque,
            s.time,
            s.phi_deg,
            s.radial_miss
        ));
    }
    out.push_str(&format!("  * chosen ({})\n", report.parameters.prefer));
    if let Some(v) = &r.verify {
        out.push_str(&format!(
            "verified ({}, rtol = atol = {:e}, samples {:e} m apart): miss {:.3e} m at t = {:.5} s\n",
            v.method, v.rtol, v.max_spacing, v.miss, v.closest_t
        ));
    }
    if let Some(o) = &report.output {
        out.push_str(&format!("chosen path written to {o}\n"));
    }
    out
}

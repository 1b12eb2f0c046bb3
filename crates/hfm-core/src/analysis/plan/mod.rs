//! Torque plans (beyond the paper's constant torque): a piecewise-constant
//! motor torque with its switching times on the control grid, and the
//! search for a two-segment plan whose TCP path passes through a target that
//! may lie beyond every constant torque's reach (the unreachable core).
//!
//! **Method** (`plan_two`). For each first torque `tau_1` of a grid (both
//! signs, [`PlanOptions::first_grid`] magnitudes each) the chain is swung
//! from the start and its state recorded at every candidate switching time
//! `t_s` (multiples of [`PlanOptions::switch_step`], on the 250 Hz control
//! grid, up to [`PlanOptions::max_switch`]). From each of those states the
//! second torque is found as a constant torque is among pegs
//! ([`super::reach_pegs`]): each path is measured by its nearest approach to
//! the target, the signed lateral distance there is bracketed over a grid of
//! `tau_2` and solved by Illinois on the torque. A path from a moving state
//! may pass the target's polar angle twice or not at all, which is why the
//! nearest approach, not the polar crossing, is the measure. Three segments
//! ([`PlanOptions::segments`], [`find_plans`]) repeat the first step from
//! every switch state of the two-segment grid (each torque of the grid, each
//! later switching time); one segment is the reach solver's constant torque.
//! More segments than [`PlanOptions::grid_segments`] are continued from the
//! grid's best plans one segment at a time (the homotopy from K to K + 1,
//! shooting with finite-difference sensitivities: module `homotopy`).
//! The grid is a search with a root solve in the last torque: every
//! plan found passes within the solver's tolerance, and
//! [`miss_distance`] re-simulates one independently at rtol 1e-12.
//!
//! **Deepening** ([`PlanOptions::deepen`]). The cost is the paths of the
//! last segment, and a slow one runs for seconds before its first cycle
//! ends. For the earliest passage (the time objective) the search first
//! traces every last path only to a horizon of [`DEEPEN_FIRST`] x the
//! switching step, then doubles it until some plan passes within it. A
//! path cut at the horizon is the whole path up to it, so a plan passing
//! before the horizon is found wherever the grid brackets the cut paths as
//! it brackets the whole ones (near a root it does: the nearest approach
//! there is the passage itself); the earliest plan then lies within the
//! first horizon that holds one, at the cost of the short paths (tested
//! against the whole search on targets across the disk).

mod fill;
mod grid;
mod homotopy;
mod options;
mod player;
mod search;
mod settle;
mod shoot;
mod smooth;
mod workspace;
mod workspace_spec;

pub use options::{
    Objective, PlanOptions, PlanResult, PlanSolution, DEEPEN_FIRST, GRID_SEGMENTS, MAX_SEGMENTS,
};
pub use player::{plan_path, play, top_speed, PlanPlayer};
pub use search::{find_plans, plan_two};
pub use smooth::staircase;
pub use workspace::{plan_coverage, PlanCoverage, PlanCoverageOptions, LAST_MAX_PATHS};
pub use workspace_spec::{run_plan_coverage, PlanCoverageResult, PlanShape, SetPlanCoverage};

use super::reach::ReachOptions;
use super::reach_pegs::passage;
use crate::error::{Error, Result};
use crate::model::Chain;
use crate::simulator::{Method, SolverOptions};
use crate::state::State;

/// The control rate the switching times lie on, Hz (the rig's loop).
pub const CONTROL_RATE: f64 = 250.0;

/// One constant-torque piece of a plan.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields))]
pub struct Segment {
    /// Start, s.
    pub start: f64,
    /// End, s.
    pub end: f64,
    /// Motor torque, N m.
    pub torque: f64,
}

/// A piecewise-constant torque from `t = 0`; the last torque is held after
/// the last segment's end.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields))]
pub struct TorquePlan {
    /// The segments, contiguous from 0.
    pub segments: Vec<Segment>,
}

impl TorquePlan {
    /// One constant torque `tau` (N m) until `end` (s).
    pub fn constant(tau: f64, end: f64) -> Self {
        Self {
            segments: vec![Segment {
                start: 0.0,
                end,
                torque: tau,
            }],
        }
    }

    /// The torque at time `t` (s): that of the segment holding `t`, the last
    /// one's after the plan ends (N m).
    pub fn torque_at(&self, t: f64) -> f64 {
        self.segments
            .iter()
            .find(|s| t < s.end)
            .or(self.segments.last())
            .map_or(0.0, |s| s.torque)
    }

    /// Check the plan: at least one segment, the first from 0, each ending
    /// after it starts where the previous one ended, finite torques within
    /// `torque_range` (N m).
    pub fn validate(&self, torque_range: (f64, f64)) -> Result<()> {
        let bad = |field, value, requirement| {
            Err(Error::InvalidOption {
                field,
                value,
                requirement,
            })
        };
        let Some(first) = self.segments.first() else {
            return bad("segments", 0.0, "a plan needs at least one segment");
        };
        if first.start != 0.0 {
            return bad(
                "segments.start",
                first.start,
                "the first segment starts at 0 s",
            );
        }
        let mut prev_end = 0.0;
        for s in &self.segments {
            if s.start != prev_end {
                return bad(
                    "segments.start",
                    s.start,
                    "each segment starts where the last ended (s)",
                );
            }
            if !(s.end.is_finite() && s.end > s.start) {
                return bad(
                    "segments.end",
                    s.end,
                    "must be finite and after the start (s)",
                );
            }
            if !(s.torque.is_finite() && s.torque >= torque_range.0 && s.torque <= torque_range.1) {
                return bad(
                    "segments.torque",
                    s.torque,
                    "must be finite and within the torque range (N m)",
                );
            }
            prev_end = s.end;
        }
        Ok(())
    }
}

/// How far the TCP under `plan` from `start` passes from `target` (m),
/// re-simulated independently of the search: DOP853 at rtol = atol =
/// 1e-12, the last segment's torque held to the end of its path's first
/// cycle (as the search measured it).
pub fn miss_distance(
    chain: &Chain,
    start: &State,
    plan: &TorquePlan,
    target: [f64; 2],
) -> Result<f64> {
    let solver = SolverOptions::with_tolerance(Method::Dop853, 1e-12);
    let last = plan.segments.last().ok_or(Error::InvalidOption {
        field: "segments",
        value: 0.0,
        requirement: "a plan needs at least one segment",
    })?;
    let from = if last.start > 0.0 {
        State::from_vector(play(chain, start, plan, &solver, last.start)?.y())
    } else {
        start.clone()
    };
    let opts = ReachOptions {
        solver,
        ..ReachOptions::default()
    };
    Ok(passage(chain, &from, last.torque, target, &opts)?.distance)
}

/// Everything `hfm plan` reports: [`find_plans`] and the chosen plan (the
/// first by [`PlanOptions::objective`]) re-simulated by [`miss_distance`]; one call for every front-end.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct PlanRun {
    /// The target, m.
    pub target: [f64; 2],
    /// Whether a plan passes through it.
    pub reachable: bool,
    /// The objective that chose the plan.
    pub objective: Objective,
    /// The chosen plan's segments (the first by the objective).
    pub segments: Option<Vec<Segment>>,
    /// Its passage time, s.
    pub passage_time: Option<f64>,
    /// Its miss distance re-simulated at rtol 1e-12, m.
    pub miss_distance: Option<f64>,
    /// Every plan found, the chosen first (by the objective, then time).
    pub plans: Vec<PlanSolution>,
    /// Why none was found.
    pub unreachable: Option<String>,
    /// The nearest passage when none was found: its plan, point (m) and
    /// distance (m).
    pub nearest: Option<(TorquePlan, [f64; 2], f64)>,
    /// The latest passage searched, s (the plans listed pass before it;
    /// `None`: the whole paths, [`PlanOptions::deepen`]).
    pub horizon: Option<f64>,
}

/// [`find_plans`], with the chosen plan re-simulated ([`PlanRun`]).
pub fn run_plan(
    chain: &Chain,
    start: &State,
    target: [f64; 2],
    opts: &PlanOptions,
) -> Result<PlanRun> {
    let mut run = PlanRun {
        target,
        reachable: false,
        objective: opts.objective,
        segments: None,
        passage_time: None,
        miss_distance: None,
        plans: Vec::new(),
        unreachable: None,
        nearest: None,
        horizon: None,
    };
    let (result, horizon) = search::find_plans_within(chain, start, target, opts)?;
    run.horizon = horizon;
    match result {
        PlanResult::Planned(plans) => {
            let best = &plans[0];
            run.miss_distance = Some(miss_distance(chain, start, &best.plan, target)?);
            run.reachable = true;
            run.segments = Some(best.plan.segments.clone());
            run.passage_time = Some(best.passage_time);
            run.plans = plans;
        }
        PlanResult::Unreachable { reason, nearest } => {
            run.unreachable = Some(reason);
            run.nearest = nearest;
        }
    }
    Ok(run)
}

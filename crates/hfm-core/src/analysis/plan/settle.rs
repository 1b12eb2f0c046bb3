//! The plans found, bounded and ordered: the speed bounds of
//! [`PlanOptions`] applied (the path's by replaying each plan) and the
//! plans sorted by the objective, ties to the earliest passage.

use super::options::{Objective, PlanOptions, PlanResult, PlanSolution};
use super::TorquePlan;
use crate::error::Result;
use crate::model::Chain;
use crate::state::State;

/// What is left of the plans found.
pub(super) enum Settled {
    /// Plans within the bounds, the first by the objective first.
    Plans(Vec<PlanSolution>),
    /// Plans were found, none within a bound: why.
    Filtered(String),
    /// No plan was found.
    None,
}

impl Settled {
    /// As the search's result: `none` says why when no plan was found, whose
    /// nearest passage was `nearest`.
    pub(super) fn into_result(
        self,
        none: impl FnOnce() -> String,
        nearest: Option<(TorquePlan, [f64; 2], f64)>,
    ) -> PlanResult {
        match self {
            Settled::Plans(p) => PlanResult::Planned(p),
            Settled::Filtered(reason) => PlanResult::Unreachable {
                reason,
                nearest: None,
            },
            Settled::None => PlanResult::Unreachable {
                reason: none(),
                nearest,
            },
        }
    }
}

/// `found` (plans of `segments` segments from `origin`) within the bounds of
/// `opts`, ordered by its objective.
pub(super) fn settle(
    chain: &Chain,
    origin: &State,
    mut found: Vec<PlanSolution>,
    opts: &PlanOptions,
    segments: usize,
) -> Result<Settled> {
    // The speed bound: plans passing faster are dropped, and said so.
    if let Some(v) = opts.max_speed {
        let slowest = found.iter().map(|p| p.speed).fold(f64::INFINITY, f64::min);
        let count = found.len();
        found.retain(|p| p.speed <= v);
        if found.is_empty() && count > 0 {
            return Ok(Settled::Filtered(format!(
                "{count} {segments}-segment plan(s) pass the target, the slowest at {slowest:.4} \
                 m/s, over the speed bound of {v} m/s"
            )));
        }
    }
    // The bound along the whole path: each plan replayed to its passage.
    if let Some(v) = opts.max_path_speed {
        for p in &mut found {
            p.top_speed = Some(super::top_speed(
                chain,
                origin,
                &p.plan,
                &opts.reach.solver,
                p.passage_time,
            )?);
        }
        let least = (found.iter().filter_map(|p| p.top_speed)).fold(f64::INFINITY, f64::min);
        let count = found.len();
        found.retain(|p| p.top_speed.is_some_and(|s| s <= v));
        if found.is_empty() && count > 0 {
            return Ok(Settled::Filtered(format!(
                "{count} {segments}-segment plan(s) pass the target, the TCP at least \
                 {least:.4} m/s on the way, over the path's speed bound of {v} m/s"
            )));
        }
    }
    if found.is_empty() {
        return Ok(Settled::None);
    }
    let key = |p: &PlanSolution| match opts.objective {
        Objective::Time => p.passage_time,
        Objective::Peak => p.peak_torque,
        Objective::Speed => p.speed,
    };
    found.sort_by(|a, b| {
        key(a)
            .total_cmp(&key(b))
            .then(a.passage_time.total_cmp(&b.passage_time))
    });
    Ok(Settled::Plans(found))
}

//! From K to K + 1 segments by continuation (plans of more than three
//! segments, [`super::find_plans`]).
//!
//! A grid of K segments costs the grid's size to the power K - 1; past three
//! it is out of reach. Instead a K-segment plan through the target is
//! **split**: its last segment `[s_K, T)` of torque `tau_K` is cut at a time
//! `t_s` of the control grid into a middle segment of torque `w` and a new
//! last one of torque `u`. At `w = u = tau_K` the split plan is the plan
//! itself and passes the target. Then `u` is moved away from `tau_K` in
//! steps of [`STEPS`] per half of the torque range (the homotopy
//! parameter), and at each step `w` is solved so that the path still passes
//! the target: the signed lateral distance of the path's nearest approach
//! from `t_s` (as the reach solver among pegs measures a path) is zero.
//!
//! **Shooting with finite-difference sensitivities.** The lateral distance
//! is a function of `w` through a whole simulation (`w` on `[s_K, t_s)`, `u`
//! after it); its derivative is taken by the secant through the last two
//! iterates, starting from the previous step's `w` and its linear
//! extrapolation (the predictor). Finite differences of the integrator
//! rather than the variational equations: the lateral distance is measured
//! at a nearest approach located on the dense output, which the variational
//! equations of the state do not differentiate without the event's own
//! sensitivity, and the recursion's Jacobian is not formed. A step whose
//! secant has not brought the lateral distance within the reach tolerance
//! (`ReachOptions::tolerance`, 1e-8 m) within [`ITERATIONS`]
//! evaluations, or whose `w` leaves the torque range, ends its branch (a
//! fold of the family or a jump of the nearest approach). Paths are traced
//! to twice the original passage time, so a branch whose passage drifts far
//! later ends too.
//!
//! Every point of every branch is a (K + 1)-segment plan through the
//! target; the caller orders them by the objective. Split times are the
//! control ticks inside the last segment, at most [`SPLITS`] of them evenly
//! spaced.

use super::options::{PlanOptions, PlanResult, PlanSolution};
use super::settle::settle;
use super::shoot::{integration_failed, passage_speed, secant};
use super::{Segment, TorquePlan, CONTROL_RATE};
use crate::analysis::reach::ReachOptions;
use crate::analysis::reach_pegs::{passage, Passage, ACCEPT};
use crate::error::Result;
use crate::model::Chain;
use crate::simulator::Simulator;
use crate::state::State;

/// Continuation steps of the new last torque per half of the torque range.
pub const STEPS: usize = 16;
/// Secant evaluations per continuation step.
pub const ITERATIONS: usize = 10;
/// Split times tried inside the last segment.
pub const SPLITS: usize = 6;
/// Plans of each level continued to the next (the first by the objective).
pub const SEEDS: usize = 3;

/// The plans of `opts.segments` segments continued level by level from the
/// grid's `result` (plans of `opts.grid_depth()`): each level splits the
/// first [`SEEDS`] plans of the one before by the objective that leave a
/// control tick inside their last segment, and keeps its
/// family within the bounds, ordered by the objective.
pub(super) fn continue_plans(
    chain: &Chain,
    start: &State,
    target: [f64; 2],
    opts: &PlanOptions,
    mut result: PlanResult,
) -> Result<PlanResult> {
    for k in opts.grid_depth() + 1..=opts.segments {
        let PlanResult::Planned(plans) = &result else {
            return Ok(result);
        };
        // The first plans by the objective that leave a tick to split at.
        let seeds: Vec<&PlanSolution> = (plans.iter())
            .filter(|p| !split_times(&p.plan, p.passage_time).is_empty())
            .take(SEEDS)
            .collect();
        if seeds.is_empty() {
            return Ok(PlanResult::Unreachable {
                reason: format!(
                    "every {}-segment plan passes the target within one control tick (4 ms) \
                     of its last switch: no tick to split its last segment at",
                    k - 1
                ),
                nearest: None,
            });
        }
        let mut family = Vec::new();
        for seed in seeds {
            family.extend(split_plans(
                chain,
                start,
                &seed.plan,
                seed.passage_time,
                target,
                &opts.reach,
            )?);
        }
        result = settle(chain, start, family, opts, k)?.into_result(
            || {
                format!(
                    "the continuation of the first {SEEDS} {}-segment plans found no \
                     {k}-segment plan through the target",
                    k - 1
                )
            },
            None,
        );
    }
    Ok(result)
}

/// The (K + 1)-segment plans continued from `plan` (K segments, its last
/// ending at its passage `passage_time`, s) from `start` through `target`
/// (m), within `reach.torque_range` (module docs).
pub(super) fn split_plans(
    chain: &Chain,
    start: &State,
    plan: &TorquePlan,
    passage_time: f64,
    target: [f64; 2],
    reach: &ReachOptions,
) -> Result<Vec<PlanSolution>> {
    let tick = 1.0 / CONTROL_RATE;
    let last = *plan.segments.last().expect("a plan has a segment");
    let head = &plan.segments[..plan.segments.len() - 1];
    let from = if last.start > 0.0 {
        State::from_vector(super::play(chain, start, plan, &reach.solver, last.start)?.y())
    } else {
        start.clone()
    };
    let splits = split_times(plan, passage_time);
    let one = |&ts: &f64| -> Result<Vec<PlanSolution>> {
        let mut found = Vec::new();
        for dir in [1.0, -1.0] {
            branch(
                chain,
                (&from, last.start),
                (last.torque, ts, passage_time),
                dir,
                target,
                reach,
                &mut |w, u, p: &Passage, speed| {
                    let mut segments = head.to_vec();
                    segments.push(Segment {
                        start: last.start,
                        end: ts,
                        torque: w,
                    });
                    segments.push(Segment {
                        start: ts,
                        end: ts + p.time.max(tick),
                        torque: u,
                    });
                    let plan = TorquePlan { segments };
                    found.push(PlanSolution::new(plan, ts + p.time, p.distance, speed));
                },
            )?;
        }
        Ok(found)
    };
    #[cfg(feature = "parallel")]
    let per_split: Vec<Vec<PlanSolution>> = {
        use rayon::prelude::*;
        splits.par_iter().map(one).collect::<Result<_>>()?
    };
    #[cfg(not(feature = "parallel"))]
    let per_split: Vec<Vec<PlanSolution>> = splits.iter().map(one).collect::<Result<_>>()?;
    Ok(per_split.into_iter().flatten().collect())
}

/// The control ticks strictly inside the last segment of `plan`, before
/// its passage at `passage_time` (s), thinned to [`SPLITS`].
fn split_times(plan: &TorquePlan, passage_time: f64) -> Vec<f64> {
    let tick = 1.0 / CONTROL_RATE;
    let last = plan.segments.last().expect("a plan has a segment");
    let first = (last.start / tick).round() as i64 + 1;
    let end = ((passage_time / tick).ceil() as i64) - 1;
    let ticks: Vec<f64> = (first..=end).map(|k| k as f64 * tick).collect();
    if ticks.len() <= SPLITS {
        ticks
    } else {
        (0..SPLITS)
            .map(|i| ticks[(i * (ticks.len() - 1)) / (SPLITS - 1)])
            .collect()
    }
}

/// The state at `ts` after `w` from `from` (at `s`, s), and the passage of
/// `u` from there, traced to `until` (s from the start).
fn shoot(
    chain: &Chain,
    (from, s): (&State, f64),
    (w, ts, u): (f64, f64, f64),
    until: f64,
    target: [f64; 2],
    reach: &ReachOptions,
) -> Result<(State, Passage)> {
    let mut sim = Simulator::new(chain.clone(), from, w, &reach.solver)?;
    sim.advance_to(ts - s)?;
    let at = State::from_vector(sim.y());
    let opts = ReachOptions {
        max_duration: (until - ts).max(1.0 / CONTROL_RATE),
        ..*reach
    };
    let p = passage(chain, &at, u, target, &opts)?;
    Ok((at, p))
}

/// One branch of the continuation from `u = w = tau` towards `dir` (+1:
/// the upper torque limit), each converged point handed to `emit` (`w`,
/// `u`, the passage, the TCP speed there).
fn branch(
    chain: &Chain,
    (from, s): (&State, f64),
    (tau, ts, passage_time): (f64, f64, f64),
    dir: f64,
    target: [f64; 2],
    reach: &ReachOptions,
    emit: &mut dyn FnMut(f64, f64, &Passage, f64),
) -> Result<()> {
    let (lo, hi) = reach.torque_range;
    let du = dir * (hi - lo) / (2 * STEPS) as f64;
    let accept = reach.tolerance.max(ACCEPT);
    let until = 2.0 * passage_time;
    // A candidate the integrator cannot follow ends the branch as a
    // non-converging one does (NaN), any other error is an error.
    let lateral = |w: f64, u: f64| -> Result<(f64, Option<(State, Passage)>)> {
        match shoot(chain, (from, s), (w, ts, u), until, target, reach) {
            Ok((at, p)) => Ok((p.lateral, Some((at, p)))),
            Err(e) if integration_failed(&e) => Ok((f64::NAN, None)),
            Err(e) => Err(e),
        }
    };
    let (mut w_prev, mut w_last) = (tau, tau);
    let mut u = tau;
    loop {
        u += du;
        if !(lo..=hi).contains(&u) {
            return Ok(());
        }
        // The predictor: the linear extrapolation of the branch so far.
        let guess = (2.0 * w_last - w_prev).clamp(lo, hi);
        let a = (w_last, lateral(w_last, u)?.0);
        let b = if guess != w_last {
            (guess, lateral(guess, u)?.0)
        } else {
            let g = (w_last + 1e-4 * (hi - lo)).min(hi);
            (g, lateral(g, u)?.0)
        };
        let solved = secant(
            |w| lateral(w, u),
            (a, b),
            (lo, hi),
            ITERATIONS,
            |l, found| {
                l.is_finite()
                    && l.abs() <= reach.tolerance
                    && found.as_ref().is_some_and(|(_, p)| p.distance <= accept)
            },
        )?;
        let Some((w, Some((at, p)))) = solved else {
            return Ok(());
        };
        emit(
            w,
            u,
            &p,
            passage_speed(chain, &at, u, p.time, &reach.solver)?,
        );
        (w_prev, w_last) = (w_last, w);
    }
}

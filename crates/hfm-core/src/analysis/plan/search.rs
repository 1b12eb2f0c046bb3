//! The search for plans through a target ([`find_plans`]; the method is in
//! the module docs of [`super`]).

use super::grid::{first_torques, prefixes, random_torques, switch_times, Prefix, SwitchState};
use super::options::{
    Objective, PlanOptions, PlanResult, PlanSolution, DEEPEN_FIRST, GRID_SEGMENTS, MAX_SEGMENTS,
};
use super::settle::settle;
use super::shoot::passage_speed;
use super::{Segment, TorquePlan, CONTROL_RATE};
use crate::analysis::coverage_pegs::PEG_MAX_DURATION;
use crate::analysis::reach::{Nearest, ReachOptions, ReachResult, Solution};
use crate::analysis::reach_pegs::reach_pegs;
use crate::error::{Error, Result};
use crate::model::Chain;
use crate::state::State;

/// Two-segment plans (`tau_1` until `t_s`, then `tau_2`) whose TCP path from
/// `start` passes through `target` (m) (module docs): [`find_plans`] with
/// two segments, whatever `opts.segments` says.
pub fn plan_two(
    chain: &Chain,
    start: &State,
    target: [f64; 2],
    opts: &PlanOptions,
) -> Result<PlanResult> {
    let opts = PlanOptions {
        segments: 2,
        ..*opts
    };
    find_plans(chain, start, target, &opts)
}

/// Plans of `opts.segments` piecewise-constant segments (1..=8) whose TCP
/// path from `start` passes through `target` (m) (module docs); one
/// segment is the reach solver's constant torque.
pub fn find_plans(
    chain: &Chain,
    start: &State,
    target: [f64; 2],
    opts: &PlanOptions,
) -> Result<PlanResult> {
    Ok(find_plans_within(chain, start, target, opts)?.0)
}

/// [`find_plans`] and the horizon it searched within (s; `None`: the whole
/// paths), which the deepening of [`PlanOptions::deepen`] chooses.
pub(super) fn find_plans_within(
    chain: &Chain,
    start: &State,
    target: [f64; 2],
    opts: &PlanOptions,
) -> Result<(PlanResult, Option<f64>)> {
    opts.reach.validate()?;
    for (field, value, requirement) in [
        (
            "max_speed",
            opts.max_speed,
            "must be positive and finite (m/s)",
        ),
        (
            "max_path_speed",
            opts.max_path_speed,
            "must be positive and finite (m/s)",
        ),
        ("horizon", opts.horizon, "must be positive and finite (s)"),
    ] {
        if let Some(value) = value.filter(|v| !(v.is_finite() && *v > 0.0)) {
            return Err(Error::InvalidOption {
                field,
                value,
                requirement,
            });
        }
    }
    if !(1..=MAX_SEGMENTS).contains(&opts.segments) {
        return Err(Error::InvalidOption {
            field: "segments",
            value: opts.segments as f64,
            requirement: "must be 1 to 8",
        });
    }
    if !(1..=GRID_SEGMENTS).contains(&opts.grid_depth()) {
        return Err(Error::InvalidOption {
            field: "grid_segments",
            value: opts.grid_depth() as f64,
            requirement: "must be 1, 2 or 3",
        });
    }
    if let Some(r) = opts.ramp {
        super::smooth::ramp_ticks(r)?;
    }
    crate::analysis::reach::validate_target(target)?;
    // No plan leaves the ideal disk: said at once, not after every search.
    let (r_t, reach) = (target[0].hypot(target[1]), chain.reach());
    if r_t >= reach {
        return Ok((
            PlanResult::Unreachable {
                reason: format!(
                    "the target lies {r_t:.4} m from the motor axis, outside the ideal \
                     workspace of radius {reach:.4} m: no plan reaches it"
                ),
                nearest: None,
            },
            None,
        ));
    }
    // The plans of the grid's search at one horizon, continued past the
    // grid's segments and ramped as asked.
    let finish = |result: PlanResult| -> Result<PlanResult> {
        let result = if opts.segments > opts.grid_depth() {
            super::homotopy::continue_plans(chain, start, target, opts, result)?
        } else {
            result
        };
        match opts.ramp {
            Some(r) => super::smooth::smooth_plans(chain, start, target, opts, r, result),
            None => Ok(result),
        }
    };
    let grid = PlanOptions {
        segments: opts.segments.min(opts.grid_depth()),
        ..*opts
    };
    let opts = &grid;
    let switches = switch_times(opts.switch_step, opts.max_switch)?;
    let (lo, hi) = opts.reach.torque_range;
    let mut firsts = first_torques((lo, hi), opts.first_grid, &[1.0, -1.0])?;
    firsts.extend(random_torques(
        (lo, hi),
        opts.random_firsts,
        opts.search_seed,
    ));
    let solver = &opts.reach.solver;
    let groups = if opts.segments == 1 {
        vec![Prefix {
            segments: Vec::new(),
            states: vec![SwitchState {
                t: 0.0,
                state: start.clone(),
            }],
        }]
    } else {
        prefixes(chain, start, opts.segments - 1, &firsts, &switches, solver)?
    };
    let deepen = opts.deepen
        && opts.horizon.is_none()
        && opts.objective == Objective::Time
        && opts.segments > 1;
    if deepen {
        // The whole paths end within PEG_MAX_DURATION of their switch.
        let whole = PEG_MAX_DURATION.min(opts.reach.max_duration) + opts.max_switch;
        let mut h = DEEPEN_FIRST * opts.switch_step;
        while h < whole {
            let result = finish(search(chain, start, target, opts, &groups, Some(h))?)?;
            if matches!(result, PlanResult::Planned(_)) {
                return Ok((result, Some(h)));
            }
            h *= 2.0;
        }
    }
    let result = finish(search(chain, start, target, opts, &groups, opts.horizon)?)?;
    Ok((result, opts.horizon))
}

/// The last segment from each switch state of `groups` (the plans from
/// `origin`), its paths traced
/// at most to `horizon` (s from the start; `None`: whole), and the plans
/// through `target` ordered by the objective.
fn search(
    chain: &Chain,
    origin: &State,
    target: [f64; 2],
    opts: &PlanOptions,
    groups: &[Prefix],
    horizon: Option<f64>,
) -> Result<PlanResult> {
    let tick = 1.0 / CONTROL_RATE;
    let (lo, hi) = opts.reach.torque_range;
    let solver = &opts.reach.solver;
    // One prefix: the last torques from each of its states, and the TCP's
    // speed at each passage found. One segment from rest is the free
    // chain's reach (its polar crossing), as `hfm reach` solves it. Each
    // state's paths end at the horizon (a state at or after it has none).
    let one = |g: &Prefix| -> Result<(ReachResult, Vec<f64>)> {
        let result = if g.segments.is_empty() {
            let states: Vec<State> = g.states.iter().map(|s| s.state.clone()).collect();
            let reach = ReachOptions {
                max_duration: horizon
                    .map_or(opts.reach.max_duration, |h| h.min(opts.reach.max_duration)),
                ..opts.reach
            };
            crate::analysis::reach::reach(chain, &states, target, &reach)?
        } else {
            let capped = |s: &SwitchState| ReachOptions {
                max_duration: horizon.map_or(opts.reach.max_duration, |h| {
                    (h - s.t).min(opts.reach.max_duration)
                }),
                ..opts.reach
            };
            let per_state = g
                .states
                .iter()
                .filter(|s| capped(s).max_duration > 0.0)
                .map(|s| reach_pegs(chain, std::slice::from_ref(&s.state), target, &capped(s)))
                .collect::<Result<Vec<_>>>()?;
            merge(per_state)
        };
        let mut speeds = Vec::new();
        if let ReachResult::Reached(sols) = &result {
            for s in sols {
                let from = &g.states[s.start].state;
                speeds.push(passage_speed(chain, from, s.torque, s.time, solver)?);
            }
        }
        Ok((result, speeds))
    };
    #[cfg(feature = "parallel")]
    let results: Vec<(ReachResult, Vec<f64>)> = {
        use rayon::prelude::*;
        groups.par_iter().map(one).collect::<Result<_>>()?
    };
    #[cfg(not(feature = "parallel"))]
    let results: Vec<(ReachResult, Vec<f64>)> = groups.iter().map(one).collect::<Result<_>>()?;
    let mut found = Vec::new();
    let mut nearest: Option<(TorquePlan, [f64; 2], f64)> = None;
    for (g, (result, speeds)) in groups.iter().zip(results) {
        let plan_of = |ts: f64, tau: f64, time: f64| {
            let mut segments = g.segments.clone();
            if let Some(last) = segments.last_mut() {
                last.end = ts;
            }
            segments.push(Segment {
                start: ts,
                end: ts + time.max(tick),
                torque: tau,
            });
            TorquePlan { segments }
        };
        match result {
            ReachResult::Reached(sols) => {
                for (s, speed) in sols.into_iter().zip(speeds) {
                    let ts = g.states[s.start].t;
                    let plan = plan_of(ts, s.torque, s.time);
                    found.push(PlanSolution::new(plan, ts + s.time, s.distance, speed));
                }
            }
            ReachResult::Unreachable {
                nearest: Some(nr), ..
            } => {
                if nearest.as_ref().is_none_or(|b| nr.distance < b.2) {
                    let ts = g.states[nr.start].t;
                    nearest = Some((plan_of(ts, nr.torque, 0.0), nr.point, nr.distance));
                }
            }
            ReachResult::Unreachable { .. } => {}
        }
    }
    Ok(
        settle(chain, origin, found, opts, opts.segments)?.into_result(
            || {
                format!(
                    "no {}-segment plan (first torques {} per sign in [{lo}, {hi}] N m, switching \
                 every {} s up to {} s) brings the path through the target",
                    opts.segments, opts.first_grid, opts.switch_step, opts.max_switch
                )
            },
            nearest,
        ),
    )
}

/// The reach among pegs from each of a prefix's states (one state each, in
/// order, the states past the horizon left out: they come last) as one
/// result over all of them: the solutions with their state's index, the
/// nearest passage of them all.
fn merge(per_state: Vec<ReachResult>) -> ReachResult {
    let mut solutions = Vec::new();
    let mut nearest: Option<crate::analysis::reach::Nearest> = None;
    let mut reason = None;
    for (i, r) in per_state.into_iter().enumerate() {
        match r {
            ReachResult::Reached(sols) => {
                solutions.extend(sols.into_iter().map(|s| Solution { start: i, ..s }));
            }
            ReachResult::Unreachable {
                reason: why,
                nearest: n,
            } => {
                if let Some(n) =
                    n.filter(|n| nearest.as_ref().is_none_or(|b| n.distance < b.distance))
                {
                    nearest = Some(Nearest { start: i, ..n });
                }
                reason.get_or_insert(why);
            }
        }
    }
    if solutions.is_empty() {
        ReachResult::Unreachable {
            reason: reason.unwrap_or_default(),
            nearest,
        }
    } else {
        ReachResult::Reached(solutions)
    }
}

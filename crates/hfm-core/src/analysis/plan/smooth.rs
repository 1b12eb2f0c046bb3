//! Smooth plans ([`super::PlanOptions::ramp`]): each switch of a plan found
//! becomes a ramp, so that the motor torque changes at a bounded rate.
//!
//! The rig plays a torque per tick of its 250 Hz loop, so a smooth profile
//! on the rig is a staircase on the control grid; the ramp is that
//! staircase here too, and every plan stays piecewise constant on the grid
//! (the player, the plan file and the rig take it as they are). A switch
//! from `a` to `b` at `t_s` becomes `n = ramp x 250` ticks of the raised
//! cosine `a + (b - a) (1 - cos(pi (j + 1) / n)) / 2`, `j = 0..n`, from
//! `t_s`: the torque reaches `b` on the ramp's last tick (a ramp of one
//! tick is the step itself), and its rate is at most
//! `pi |b - a| / (2 ramp)` between ticks.
//!
//! The ramps change the path, so the last torque `u` is shot again: the
//! path from the last ramp's end under `u` (the ramp towards `u` depends on
//! `u` too) must pass the target, its signed lateral distance at the
//! nearest approach zero to the reach tolerance, by the secant from the
//! plan's own last torque (as the continuation does, module `homotopy`). A
//! plan whose segments (but the last) are shorter than the ramp, which
//! passes before its last ramp ends, or whose secant does not converge
//! within [`ITERATIONS`] evaluations inside the torque range, is dropped.

use super::options::{PlanOptions, PlanResult, PlanSolution};
use super::settle::settle;
use super::shoot::{integration_failed, passage_speed, secant};
use super::{Segment, TorquePlan, CONTROL_RATE};
use crate::analysis::reach::ReachOptions;
use crate::analysis::reach_pegs::{passage, Passage, ACCEPT};
use crate::error::Result;
use crate::model::Chain;
use crate::state::State;

/// Secant evaluations of the last torque per plan.
pub const ITERATIONS: usize = 12;

/// The ticks of a ramp of `ramp` s (a positive multiple of the control
/// period).
pub(super) fn ramp_ticks(ramp: f64) -> Result<usize> {
    super::grid::control_ticks("ramp", ramp)
}

/// The plan of `pieces` (each piece's start, s, on the control grid, and
/// torque, N m; the first from 0) with every switch a ramp of `n` ticks
/// (module docs), the last torque held from the last ramp's last tick to
/// `end` (s).
pub fn staircase(pieces: &[(f64, f64)], n: usize, end: f64) -> TorquePlan {
    let tick = 1.0 / CONTROL_RATE;
    let mut segments = vec![Segment {
        start: 0.0,
        end: f64::NAN,
        torque: pieces[0].1,
    }];
    for w in pieces.windows(2) {
        let ((_, a), (ts, b)) = (w[0], w[1]);
        let k0 = (ts * CONTROL_RATE).round() as i64;
        for j in 0..n {
            let start = (k0 + j as i64) as f64 * tick;
            let s = 0.5 * (1.0 - (std::f64::consts::PI * (j + 1) as f64 / n as f64).cos());
            segments.last_mut().expect("a segment").end = start;
            segments.push(Segment {
                start,
                end: f64::NAN,
                torque: if j + 1 == n { b } else { a + (b - a) * s },
            });
        }
    }
    let last = segments.last_mut().expect("a segment");
    last.end = end.max(last.start + tick);
    TorquePlan { segments }
}

/// The plans of `result` with their switches ramped (module docs), within
/// the bounds of `opts` and ordered by its objective.
pub(super) fn smooth_plans(
    chain: &Chain,
    start: &State,
    target: [f64; 2],
    opts: &PlanOptions,
    ramp: f64,
    result: PlanResult,
) -> Result<PlanResult> {
    let PlanResult::Planned(plans) = result else {
        return Ok(result);
    };
    let n = ramp_ticks(ramp)?;
    let count = plans.len();
    let one = |p: &PlanSolution| smooth_one(chain, start, p, target, n, &opts.reach);
    #[cfg(feature = "parallel")]
    let smoothed: Vec<Option<PlanSolution>> = {
        use rayon::prelude::*;
        plans.par_iter().map(one).collect::<Result<_>>()?
    };
    #[cfg(not(feature = "parallel"))]
    let smoothed: Vec<Option<PlanSolution>> = plans.iter().map(one).collect::<Result<_>>()?;
    let found: Vec<PlanSolution> = smoothed.into_iter().flatten().collect();
    Ok(
        settle(chain, start, found, opts, opts.segments)?.into_result(
            || {
                format!(
                    "{count} {}-segment plan(s) pass the target with steps, none once its \
                 switches are ramps of {ramp} s (a segment shorter than the ramp, a passage \
                 before the last ramp ends, or no last torque passing the target)",
                    opts.segments
                )
            },
            None,
        ),
    )
}

/// One plan ramped, its last torque shot again (module docs); `None`:
/// dropped.
fn smooth_one(
    chain: &Chain,
    start: &State,
    p: &PlanSolution,
    target: [f64; 2],
    n: usize,
    reach: &ReachOptions,
) -> Result<Option<PlanSolution>> {
    let tick = 1.0 / CONTROL_RATE;
    let ramp = n as f64 * tick;
    let segs = &p.plan.segments;
    let pieces: Vec<(f64, f64)> = segs.iter().map(|s| (s.start, s.torque)).collect();
    if segs.len() == 1 {
        return Ok(Some(p.clone()));
    }
    // Every segment between the first and the last must hold its ramp.
    if segs[1..segs.len() - 1]
        .iter()
        .any(|s| s.end - s.start < ramp - 1e-12)
    {
        return Ok(None);
    }
    let tau = pieces[pieces.len() - 1].1;
    // The last torque is held from the ramp's last tick (the staircase's
    // own start of it, so that the player lands on it exactly).
    let ramp_end = staircase(&pieces, n, f64::NAN)
        .segments
        .last()
        .expect("a segment")
        .start;
    if p.passage_time <= ramp_end {
        return Ok(None);
    }
    let (lo, hi) = reach.torque_range;
    let until = 2.0 * p.passage_time;
    // The path under the last torque `u`, from the last ramp's end.
    let shoot = |u: f64| -> Result<(State, Passage)> {
        let mut with = pieces.clone();
        with.last_mut().expect("a piece").1 = u;
        let plan = staircase(&with, n, ramp_end + tick);
        let at = State::from_vector(super::play(chain, start, &plan, &reach.solver, ramp_end)?.y());
        let opts = ReachOptions {
            max_duration: (until - ramp_end).max(tick),
            ..*reach
        };
        Ok((at.clone(), passage(chain, &at, u, target, &opts)?))
    };
    // A candidate the integrator cannot follow: no answer (NaN).
    let lateral = |u: f64| -> Result<(f64, Option<(State, Passage)>)> {
        match shoot(u) {
            Ok((at, q)) => Ok((q.lateral, Some((at, q)))),
            Err(e) if integration_failed(&e) => Ok((f64::NAN, None)),
            Err(e) => Err(e),
        }
    };
    let converged = |l: f64| l.is_finite() && l.abs() <= reach.tolerance;
    let a = lateral(tau)?;
    let solved = if converged(a.0) {
        Some((tau, a.1))
    } else {
        let du = 1e-4 * (hi - lo);
        let b0 = if tau + du <= hi { tau + du } else { tau - du };
        let b = (b0, lateral(b0)?.0);
        secant(lateral, ((tau, a.0), b), (lo, hi), ITERATIONS, |l, _| {
            converged(l)
        })?
    };
    let Some((u, Some((at, q)))) = solved else {
        return Ok(None);
    };
    if q.distance > reach.tolerance.max(ACCEPT) {
        return Ok(None);
    }
    let speed = passage_speed(chain, &at, u, q.time, &reach.solver)?;
    let mut with = pieces;
    with.last_mut().expect("a piece").1 = u;
    let plan = staircase(&with, n, ramp_end + q.time);
    Ok(Some(PlanSolution::new(
        plan,
        ramp_end + q.time,
        q.distance,
        speed,
    )))
}

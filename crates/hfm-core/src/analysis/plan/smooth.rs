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
use super::{Segment, TorquePlan, CONTROL_RATE};
use crate::analysis::reach::ReachOptions;
use crate::analysis::reach_pegs::{passage, ACCEPT};
use crate::dynamics::kinematics::tcp_velocity;
use crate::error::{Error, Result};
use crate::model::Chain;
use crate::simulator::Simulator;
use crate::state::State;

/// Secant evaluations of the last torque per plan.
pub const ITERATIONS: usize = 12;

/// The ticks of a ramp of `ramp` s (a positive multiple of the control
/// period).
pub(super) fn ramp_ticks(ramp: f64) -> Result<usize> {
    let n = (ramp * CONTROL_RATE).round();
    if !(n >= 1.0 && (n / CONTROL_RATE - ramp).abs() < 1e-9) {
        return Err(Error::InvalidOption {
            field: "ramp",
            value: ramp,
            requirement: "must be a positive multiple of the control period 1/250 s",
        });
    }
    Ok(n as usize)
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
    let shoot = |u: f64| -> Result<(State, crate::analysis::reach_pegs::Passage)> {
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
    let lateral = |u: f64| -> Result<f64> {
        match shoot(u) {
            Ok((_, q)) => Ok(q.lateral),
            Err(e) if super::homotopy::integration_failed(&e) => Ok(f64::NAN),
            Err(e) => Err(e),
        }
    };
    let accept = reach.tolerance.max(ACCEPT);
    let mut a = (tau, lateral(tau)?);
    let du = 1e-4 * (hi - lo);
    let b0 = if tau + du <= hi { tau + du } else { tau - du };
    let mut b = (b0, lateral(b0)?);
    let mut solved = None;
    if a.1.is_finite() && a.1.abs() <= reach.tolerance {
        solved = Some(tau);
    }
    for _ in 0..ITERATIONS {
        if solved.is_some() || !(a.1.is_finite() && b.1.is_finite()) || a.1 == b.1 {
            break;
        }
        let u = b.0 - b.1 * (b.0 - a.0) / (b.1 - a.1);
        if !(lo..=hi).contains(&u) {
            break;
        }
        let l = lateral(u)?;
        if l.is_finite() && l.abs() <= reach.tolerance {
            solved = Some(u);
            break;
        }
        (a, b) = (b, (u, l));
    }
    let Some(u) = solved else {
        return Ok(None);
    };
    let (at, q) = shoot(u)?;
    if q.distance > accept {
        return Ok(None);
    }
    let mut sim = Simulator::new(chain.clone(), &at, u, &reach.solver)?;
    sim.advance_to(q.time)?;
    let y = State::from_vector(sim.y());
    let [vx, vy] = tcp_velocity(chain, &y.theta, &y.omega);
    let mut with = pieces;
    with.last_mut().expect("a piece").1 = u;
    let plan = staircase(&with, n, ramp_end + q.time);
    let peak = plan
        .segments
        .iter()
        .map(|s| s.torque.abs())
        .fold(0.0, f64::max);
    Ok(Some(PlanSolution {
        plan,
        passage_time: ramp_end + q.time,
        distance: q.distance,
        peak_torque: peak,
        speed: vx.hypot(vy),
        top_speed: None,
    }))
}

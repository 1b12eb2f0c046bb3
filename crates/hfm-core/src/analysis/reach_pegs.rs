//! The reach solver among pegs (docs/obstacles.md, "Reach among pegs").
//!
//! The free chain's solver brackets `r_tau(phi_t) - r_t` at the target's
//! polar angle; among pegs a path may stop, reverse or wrap, so it may pass
//! a polar angle several times or never. Here each path is measured by its
//! **nearest approach** to the target instead: the local minima of
//! `|p(t) - target|` are the roots of the closing rate
//! `g(t) = (p - target) . p'` rising through zero, located on the dense
//! output by the Illinois method; the nearest of them is the path's passage.
//! Its **signed lateral distance** `l = (p' x (target - p)) / |p'|` (the
//! target left of the motion: positive) equals `+-|p - target|` at an
//! interior minimum and changes sign where the family sweeps across the
//! target. Sign changes of `l` between adjacent torques of the grid are
//! solved by Illinois on the torque, and a root is a solution when its
//! passage lies within the tolerance of the target. Where the nearest
//! approach jumps from one part of the path to another (the family parts
//! at a peg), `l` jumps too and the root found there misses by the jump: it
//! is dropped.
//!
//! Paths end as for the coverage among pegs: at the end of the first cycle,
//! at rest against a peg, or at [`PEG_MAX_DURATION`].
//! The closing rate is sampled at four points of each step, so a minimum
//! is missed only within a quarter step of a maximum.

use super::coverage_pegs::PEG_MAX_DURATION;
use super::path::held_by_peg;
use super::reach::{solve, Nearest, ReachOptions, ReachResult, Solution};
use crate::contact::Pegs;
use crate::dynamics::kinematics::{tcp, tcp_velocity};
use crate::error::{Error, Result};
use crate::integrate::event::illinois;
use crate::model::Chain;
use crate::simulator::Simulator;
use crate::state::State;

/// A passage within this distance of the target (m), or within the
/// solver's tolerance if larger, is a solution.
pub const ACCEPT: f64 = 1e-6;

/// Pieces of each step in which the closing rate is sampled on the dense
/// output: a minimum of the distance is missed only if it lies within a
/// quarter step of a maximum.
const SUBSTEPS: usize = 4;

/// Evaluations after which a bracket whose |l| has not halved is a jump,
/// not a root ([`reach_pegs`]).
const STALL: usize = 12;

/// The nearest approach of one path to the target.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct Passage {
    /// Signed lateral distance, m (NaN where the nearest point is an end of
    /// the path, which has no side).
    pub lateral: f64,
    /// `|p - target|`, m.
    pub distance: f64,
    /// Time, s.
    pub time: f64,
    /// Polar angle swept, rad.
    pub phi: f64,
    /// The TCP there, m.
    pub point: [f64; 2],
}

/// TCP, its velocity, and the closing rate `(p - target) . p'` at `y`.
fn closing(chain: &Chain, y: &[f64], target: [f64; 2]) -> ([f64; 2], [f64; 2], f64) {
    let n = chain.links();
    let p = tcp(chain, &y[..n]);
    let v = tcp_velocity(chain, &y[..n], &y[n..]);
    let g = (p[0] - target[0]) * v[0] + (p[1] - target[1]) * v[1];
    (p, v, g)
}

/// The nearest approach of the path of `tau` from `start` to `target`.
pub(super) fn passage(
    chain: &Chain,
    start: &State,
    tau: f64,
    target: [f64; 2],
    opts: &ReachOptions,
) -> Result<Passage> {
    let mut sim = Simulator::new(chain.clone(), start, tau, &opts.solver)?;
    let sign = tau.signum();
    let cap = opts.max_duration.min(PEG_MAX_DURATION);
    let mut pegs = Pegs::of(chain);
    let (p0, _, mut g_prev) = closing(chain, sim.y(), target);
    let dist = |p: [f64; 2]| (p[0] - target[0]).hypot(p[1] - target[1]);
    // The start is an end of the path: a candidate without a side.
    let mut best = Passage {
        lateral: f64::NAN,
        distance: dist(p0),
        time: 0.0,
        phi: 0.0,
        point: p0,
    };
    while sim.t() < cap {
        sim.step(cap)?;
        let end = sim.first_cycle_in_step(sign);
        let until = end.unwrap_or(sim.t());
        let t0 = sim.t_prev();
        let (p1, _, g1) = {
            let (c, y) = sim.dense_view(until);
            closing(c, y, target)
        };
        // The step in SUBSTEPS pieces on the dense output, so that a minimum
        // and a maximum of the distance within one step are both seen.
        let (mut ta, mut ga) = (t0, g_prev);
        for j in 1..=SUBSTEPS {
            let tb = if j == SUBSTEPS {
                until
            } else {
                t0 + (until - t0) * j as f64 / SUBSTEPS as f64
            };
            let gb = if j == SUBSTEPS {
                g1
            } else {
                let (c, y) = sim.dense_view(tb);
                closing(c, y, target).2
            };
            if ga < 0.0 && gb >= 0.0 {
                let t = illinois(
                    |t| {
                        let (c, y) = sim.dense_view(t);
                        closing(c, y, target).2
                    },
                    (ta, ga),
                    (tb, gb),
                    1e-14 * until.max(1e-3),
                );
                let (p, v, _) = {
                    let (c, y) = sim.dense_view(t);
                    closing(c, y, target)
                };
                let d = dist(p);
                if d < best.distance {
                    let cross = v[0] * (target[1] - p[1]) - v[1] * (target[0] - p[0]);
                    best = Passage {
                        lateral: d.copysign(cross),
                        distance: d,
                        time: t,
                        phi: sim.phi_at(t),
                        point: p,
                    };
                }
            }
            (ta, ga) = (tb, gb);
        }
        g_prev = g1;
        if end.is_some() || held_by_peg(pegs.as_mut(), sim.y()) || sim.t() >= cap {
            // The end of the path: a candidate without a side.
            if dist(p1) < best.distance {
                best = Passage {
                    lateral: f64::NAN,
                    distance: dist(p1),
                    time: until,
                    phi: sim.phi_at(until),
                    point: p1,
                };
            }
            break;
        }
    }
    Ok(best)
}

/// A target no path can reach: inside a peg (its centre within `R + r_link`).
fn inside_peg(chain: &Chain, target: [f64; 2]) -> Option<String> {
    let o = chain.obstacles()?;
    let rl = o.contact.link_radius;
    (o.pegs.iter().enumerate())
        .find(|(_, p)| (target[0] - p.x).hypot(target[1] - p.y) < p.radius + rl)
        .map(|(i, p)| {
            format!(
                "the target lies inside peg {} (centre ({}, {}) m, radius {} m plus the link radius {} m): the TCP cannot get there",
                i + 1,
                p.x,
                p.y,
                p.radius,
                rl
            )
        })
}

/// [`super::reach::reach`] among pegs (the options already checked).
pub(super) fn reach_pegs(
    chain: &Chain,
    starts: &[State],
    target: [f64; 2],
    opts: &ReachOptions,
) -> Result<ReachResult> {
    crate::contact::check_starts(chain, starts)?;
    if let Some(reason) = inside_peg(chain, target) {
        return Ok(ReachResult::Unreachable {
            reason,
            nearest: None,
        });
    }
    let (lo, hi) = opts.torque_range;
    let accept = opts.tolerance.max(ACCEPT);
    let mut solutions = Vec::new();
    let mut nearest: Option<Nearest> = None;
    for (si, start) in starts.iter().enumerate() {
        for sign in [1.0, -1.0] {
            let Some(mags) = super::reach::magnitudes(sign, (lo, hi), opts.grid) else {
                continue;
            };
            let eval = |m: &f64| passage(chain, start, sign * m, target, opts);
            #[cfg(feature = "parallel")]
            let values: Vec<Passage> = {
                use rayon::prelude::*;
                mags.par_iter().map(eval).collect::<Result<_>>()?
            };
            #[cfg(not(feature = "parallel"))]
            let values: Vec<Passage> = mags.iter().map(eval).collect::<Result<_>>()?;
            for (m, v) in mags.iter().zip(&values) {
                if nearest.as_ref().is_none_or(|n| v.distance < n.distance) {
                    nearest = Some(Nearest {
                        start: si,
                        torque: sign * m,
                        point: v.point,
                        distance: v.distance,
                    });
                }
            }
            for i in 0..mags.len() - 1 {
                let (g0, g1) = (values[i].lateral, values[i + 1].lateral);
                // Same side, or an end of the path (NaN): no bracket.
                if g0.is_nan() || g1.is_nan() || g0 * g1 > 0.0 {
                    continue;
                }
                let mut fail: Option<Error> = None;
                // A jump of the nearest approach (module docs) is no root:
                // Illinois creeps up on it with |l| as large as at the
                // ends; after STALL evaluations without |l| halving, the
                // bracket is given up (a continuous root has by then
                // shrunk |l| by orders).
                let (mut calls, mut least) = (0usize, g0.abs().min(g1.abs()));
                let start_least = least;
                let mut stalled = false;
                let mut g = |m: f64| {
                    if stalled {
                        return 0.0;
                    }
                    let v = match passage(chain, start, sign * m, target, opts) {
                        Ok(p) if p.lateral.is_finite() => p.lateral,
                        Ok(p) => p.distance.copysign(g1),
                        Err(e) => {
                            fail = Some(e);
                            g1
                        }
                    };
                    calls += 1;
                    least = least.min(v.abs());
                    if calls >= STALL && least > 0.5 * start_least {
                        stalled = true;
                        return 0.0;
                    }
                    v
                };
                let m = solve(&mut g, (mags[i], g0), (mags[i + 1], g1), opts.tolerance);
                if let Some(e) = fail {
                    return Err(e);
                }
                if stalled {
                    continue;
                }
                let p = passage(chain, start, sign * m, target, opts)?;
                let duplicate = solutions
                    .iter()
                    .any(|s: &Solution| s.start == si && s.torque == sign * m);
                if p.distance <= accept && !duplicate {
                    solutions.push(Solution {
                        start: si,
                        torque: sign * m,
                        time: p.time,
                        phi: p.phi,
                        distance: p.distance,
                    });
                }
            }
        }
    }
    if solutions.is_empty() {
        let reason = format!(
            "no torque in [{lo}, {hi}] N m brings the path through the target among the pegs \
             (paths traced to the end of their first cycle, rest against a peg or {cap} s; \
             a finer --grid may find torques between the grid's)",
            cap = opts.max_duration.min(PEG_MAX_DURATION)
        );
        return Ok(ReachResult::Unreachable { reason, nearest });
    }
    Ok(ReachResult::Reached(solutions))
}

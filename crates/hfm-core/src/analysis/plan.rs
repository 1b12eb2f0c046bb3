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
//! nearest approach, not the polar crossing, is the measure. This is a grid
//! search with a root solve in the last torque (no sensitivities): every
//! plan found passes within the solver's tolerance, and
//! [`miss_distance`] re-simulates one independently at rtol 1e-12.

use super::reach::{magnitudes, ReachOptions, ReachResult};
use super::reach_pegs::{passage, reach_pegs};
use crate::error::{Error, Result};
use crate::model::Chain;
use crate::simulator::{Method, Simulator, SolverOptions};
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

/// Play `plan` on `chain` from `start` until `until` (s): the simulator
/// there, each torque switched at its segment's start.
pub fn play(
    chain: &Chain,
    start: &State,
    plan: &TorquePlan,
    solver: &SolverOptions,
    until: f64,
) -> Result<Simulator> {
    plan.validate((f64::NEG_INFINITY, f64::INFINITY))?;
    let mut sim = Simulator::new(chain.clone(), start, plan.segments[0].torque, solver)?;
    for s in &plan.segments[1..] {
        if s.start >= until {
            break;
        }
        sim.advance_to(s.start)?;
        sim.set_torque(s.torque)?;
    }
    sim.advance_to(until)?;
    Ok(sim)
}

/// What [`plan_two`] searches.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlanOptions {
    /// The second torque's search (torque range, grid, tolerance, solver).
    pub reach: ReachOptions,
    /// First torques per sign (geometric, as the reach grid).
    pub first_grid: usize,
    /// Step of the candidate switching times, s (a multiple of 1/250 s).
    pub switch_step: f64,
    /// Latest switching time, s.
    pub max_switch: f64,
}

impl Default for PlanOptions {
    fn default() -> Self {
        Self {
            reach: ReachOptions::default(),
            first_grid: 6,
            switch_step: 0.02,
            max_switch: 0.2,
        }
    }
}

/// A plan through the target.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct PlanSolution {
    /// The plan; its last segment ends at the passage.
    pub plan: TorquePlan,
    /// When the TCP passes the target, s.
    pub passage_time: f64,
    /// How far from the target it passes, m (the search's own simulation).
    pub distance: f64,
}

/// What [`plan_two`] found.
#[derive(Debug, Clone, PartialEq)]
pub enum PlanResult {
    /// Plans through the target, earliest passage first.
    Planned(Vec<PlanSolution>),
    /// None: why, and the nearest passage seen (its plan, point and distance, m).
    Unreachable {
        /// Why.
        reason: String,
        /// The nearest passage of the search, if any path was traced.
        nearest: Option<(TorquePlan, [f64; 2], f64)>,
    },
}

/// Two-segment plans (`tau_1` until `t_s`, then `tau_2`) whose TCP path from
/// `start` passes through `target` (m) (module docs).
pub fn plan_two(
    chain: &Chain,
    start: &State,
    target: [f64; 2],
    opts: &PlanOptions,
) -> Result<PlanResult> {
    opts.reach.validate()?;
    let tick = 1.0 / CONTROL_RATE;
    let steps = (opts.switch_step / tick).round();
    if !(steps >= 1.0 && (steps * tick - opts.switch_step).abs() < 1e-9) {
        return Err(Error::InvalidOption {
            field: "switch_step",
            value: opts.switch_step,
            requirement: "must be a positive multiple of the control period 1/250 s",
        });
    }
    if !(opts.max_switch.is_finite() && opts.max_switch >= opts.switch_step) {
        return Err(Error::InvalidOption {
            field: "max_switch",
            value: opts.max_switch,
            requirement: "must be finite and at least one switching step (s)",
        });
    }
    let switches: Vec<f64> = (1..)
        .map(|k| (k as f64 * steps) * tick)
        .take_while(|t| *t <= opts.max_switch + 1e-12)
        .collect();
    let (lo, hi) = opts.reach.torque_range;
    let mut firsts = Vec::new();
    for sign in [1.0, -1.0] {
        if let Some(m) = magnitudes(sign, (lo, hi), opts.first_grid.max(2)) {
            // The grid's ends by exp(ln) may round past the range.
            firsts.extend(m.into_iter().map(|m| (sign * m).clamp(lo, hi)));
        }
    }
    let n = chain.links();
    // One first torque: its states at the switching times, and the second
    // torques from each.
    let one = |&tau1: &f64| -> Result<(f64, ReachResult)> {
        let mut sim = Simulator::new(chain.clone(), start, tau1, &opts.reach.solver)?;
        let mut states = Vec::with_capacity(switches.len());
        for &ts in &switches {
            sim.advance_to(ts)?;
            states.push(State {
                theta: sim.y()[..n].to_vec(),
                omega: sim.y()[n..].to_vec(),
            });
        }
        Ok((tau1, reach_pegs(chain, &states, target, &opts.reach)?))
    };
    #[cfg(feature = "parallel")]
    let results: Vec<(f64, ReachResult)> = {
        use rayon::prelude::*;
        firsts.par_iter().map(one).collect::<Result<_>>()?
    };
    #[cfg(not(feature = "parallel"))]
    let results: Vec<(f64, ReachResult)> = firsts.iter().map(one).collect::<Result<_>>()?;
    let mut found = Vec::new();
    let mut nearest: Option<(TorquePlan, [f64; 2], f64)> = None;
    for (tau1, result) in results {
        let plan_of = |ts: f64, tau2: f64, time: f64| TorquePlan {
            segments: vec![
                Segment {
                    start: 0.0,
                    end: ts,
                    torque: tau1,
                },
                Segment {
                    start: ts,
                    end: ts + time.max(tick),
                    torque: tau2,
                },
            ],
        };
        match result {
            ReachResult::Reached(sols) => {
                for s in sols {
                    let ts = switches[s.start];
                    found.push(PlanSolution {
                        plan: plan_of(ts, s.torque, s.time),
                        passage_time: ts + s.time,
                        distance: s.distance,
                    });
                }
            }
            ReachResult::Unreachable {
                nearest: Some(nr), ..
            } => {
                if nearest.as_ref().is_none_or(|b| nr.distance < b.2) {
                    let ts = switches[nr.start];
                    nearest = Some((plan_of(ts, nr.torque, 0.0), nr.point, nr.distance));
                }
            }
            ReachResult::Unreachable { .. } => {}
        }
    }
    if found.is_empty() {
        return Ok(PlanResult::Unreachable {
            reason: format!(
                "no two-segment plan (first torques {} per sign in [{lo}, {hi}] N m, switching \
                 every {} s up to {} s) brings the path through the target",
                opts.first_grid, opts.switch_step, opts.max_switch
            ),
            nearest,
        });
    }
    found.sort_by(|a, b| a.passage_time.total_cmp(&b.passage_time));
    Ok(PlanResult::Planned(found))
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
    let n = chain.links();
    let from = if last.start > 0.0 {
        let sim = play(chain, start, plan, &solver, last.start)?;
        State {
            theta: sim.y()[..n].to_vec(),
            omega: sim.y()[n..].to_vec(),
        }
    } else {
        start.clone()
    };
    let opts = ReachOptions {
        solver,
        ..ReachOptions::default()
    };
    Ok(passage(chain, &from, last.torque, target, &opts)?.distance)
}

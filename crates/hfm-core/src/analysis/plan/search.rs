//! The search for a two-segment plan through a target ([`plan_two`]; the
//! method is in the module docs of [`super`]).

use super::{Segment, TorquePlan, CONTROL_RATE};
use crate::analysis::reach::{magnitudes, ReachOptions, ReachResult};
use crate::analysis::reach_pegs::reach_pegs;
use crate::dynamics::kinematics::tcp_velocity;
use crate::error::{Error, Result};
use crate::model::Chain;
use crate::simulator::Simulator;
use crate::state::State;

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
    /// Which plan comes first.
    pub objective: Objective,
}

/// Which of the plans found comes first (ties: the earliest passage).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "lowercase"))]
pub enum Objective {
    /// The earliest passage through the target.
    #[default]
    Time,
    /// The smallest peak torque, max |tau| over the segments.
    Peak,
    /// The lowest TCP speed at the target (for grasping).
    Speed,
}

impl Objective {
    /// Its name, as the CLI and the JSON spell it.
    pub fn name(self) -> &'static str {
        match self {
            Objective::Time => "time",
            Objective::Peak => "peak",
            Objective::Speed => "speed",
        }
    }

    /// The objective named `name` (`time`, `peak`, `speed`).
    pub fn parse(name: &str) -> Option<Self> {
        [Objective::Time, Objective::Peak, Objective::Speed]
            .into_iter()
            .find(|o| o.name() == name)
    }
}

impl Default for PlanOptions {
    fn default() -> Self {
        Self {
            reach: ReachOptions::default(),
            first_grid: 6,
            switch_step: 0.02,
            max_switch: 0.2,
            objective: Objective::Time,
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
    /// The largest |torque| of its segments, N m.
    pub peak_torque: f64,
    /// The TCP's speed at the passage, m/s.
    pub speed: f64,
}

/// What [`plan_two`] found.
#[derive(Debug, Clone, PartialEq)]
pub enum PlanResult {
    /// Plans through the target, the first by the objective first.
    Planned(Vec<PlanSolution>),
    /// None: why, and the nearest passage seen (its plan, point and distance, m).
    Unreachable {
        /// Why.
        reason: String,
        /// The nearest passage of the search, if any path was traced.
        nearest: Option<(TorquePlan, [f64; 2], f64)>,
    },
}

/// The candidate switching times: multiples of `step` (s, itself a multiple
/// of the control period) up to `max` (s).
pub(super) fn switch_times(step: f64, max: f64) -> Result<Vec<f64>> {
    let tick = 1.0 / CONTROL_RATE;
    let steps = (step / tick).round();
    if !(steps >= 1.0 && (steps * tick - step).abs() < 1e-9) {
        return Err(Error::InvalidOption {
            field: "switch_step",
            value: step,
            requirement: "must be a positive multiple of the control period 1/250 s",
        });
    }
    if !(max.is_finite() && max >= step) {
        return Err(Error::InvalidOption {
            field: "max_switch",
            value: max,
            requirement: "must be finite and at least one switching step (s)",
        });
    }
    Ok((1..)
        .map(|k| (k as f64 * steps) * tick)
        .take_while(|t| *t <= max + 1e-12)
        .collect())
}

/// The torques of a segment's grid: `grid` magnitudes per sign of `signs`
/// within `range` (N m), spaced as the reach grid.
pub(super) fn first_torques(range: (f64, f64), grid: usize, signs: &[f64]) -> Result<Vec<f64>> {
    if grid < 2 {
        return Err(Error::InvalidOption {
            field: "first_grid",
            value: grid as f64,
            requirement: "must be at least 2",
        });
    }
    let mut torques = Vec::new();
    for &sign in signs {
        if let Some(m) = magnitudes(sign, range, grid) {
            torques.extend(m.into_iter().map(|m| sign * m));
        }
    }
    Ok(torques)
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
    let switches = switch_times(opts.switch_step, opts.max_switch)?;
    let (lo, hi) = opts.reach.torque_range;
    let firsts = first_torques((lo, hi), opts.first_grid, &[1.0, -1.0])?;
    // One first torque: its states at the switching times, and the second
    // torques from each.
    // and the TCP's speed at each passage found.
    let solver = &opts.reach.solver;
    let one = |&tau1: &f64| -> Result<(f64, ReachResult, Vec<f64>)> {
        let mut sim = Simulator::new(chain.clone(), start, tau1, solver)?;
        let mut states = Vec::with_capacity(switches.len());
        for &ts in &switches {
            sim.advance_to(ts)?;
            states.push(State::from_vector(sim.y()));
        }
        let result = reach_pegs(chain, &states, target, &opts.reach)?;
        let mut speeds = Vec::new();
        if let ReachResult::Reached(sols) = &result {
            for s in sols {
                let mut sim = Simulator::new(chain.clone(), &states[s.start], s.torque, solver)?;
                sim.advance_to(s.time)?;
                let at = State::from_vector(sim.y());
                let [vx, vy] = tcp_velocity(chain, &at.theta, &at.omega);
                speeds.push(vx.hypot(vy));
            }
        }
        Ok((tau1, result, speeds))
    };
    #[cfg(feature = "parallel")]
    let results: Vec<(f64, ReachResult, Vec<f64>)> = {
        use rayon::prelude::*;
        firsts.par_iter().map(one).collect::<Result<_>>()?
    };
    #[cfg(not(feature = "parallel"))]
    let results: Vec<(f64, ReachResult, Vec<f64>)> =
        firsts.iter().map(one).collect::<Result<_>>()?;
    let mut found = Vec::new();
    let mut nearest: Option<(TorquePlan, [f64; 2], f64)> = None;
    for (tau1, result, speeds) in results {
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
                for (s, speed) in sols.into_iter().zip(speeds) {
                    let ts = switches[s.start];
                    found.push(PlanSolution {
                        plan: plan_of(ts, s.torque, s.time),
                        passage_time: ts + s.time,
                        distance: s.distance,
                        peak_torque: tau1.abs().max(s.torque.abs()),
                        speed,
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
    Ok(PlanResult::Planned(found))
}

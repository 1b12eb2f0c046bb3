//! The grid of the plan search: the candidate switching times on the
//! control grid, the torques of a segment's grid, and the prefixes of
//! segments with the chain's states at each candidate switch.

use super::{Segment, CONTROL_RATE};
use crate::analysis::reach::magnitudes;
use crate::error::{Error, Result};
use crate::model::Chain;
use crate::simulator::Simulator;
use crate::state::State;

/// The control ticks in `value` (s), which the option `field` requires to
/// be a positive multiple of the control period.
pub(super) fn control_ticks(field: &'static str, value: f64) -> Result<usize> {
    let tick = 1.0 / CONTROL_RATE;
    let ticks = (value / tick).round();
    if !(ticks >= 1.0 && (ticks * tick - value).abs() < 1e-9) {
        return Err(Error::InvalidOption {
            field,
            value,
            requirement: "must be a positive multiple of the control period 1/250 s",
        });
    }
    Ok(ticks as usize)
}

/// The candidate switching times: multiples of `step` (s, itself a multiple
/// of the control period) up to `max` (s).
pub(super) fn switch_times(step: f64, max: f64) -> Result<Vec<f64>> {
    let tick = 1.0 / CONTROL_RATE;
    let steps = control_ticks("switch_step", step)? as f64;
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

/// A state at a candidate switching time.
pub(super) struct SwitchState {
    /// When, s.
    pub t: f64,
    pub state: State,
}

/// The states of the chain swung from `from` (at `t0`, s) under the torque
/// `tau` (N m), at each switching time of `switches` after `t0`.
pub(super) fn states_after(
    chain: &Chain,
    (t0, from): (f64, &State),
    tau: f64,
    switches: &[f64],
    solver: &crate::simulator::SolverOptions,
) -> Result<Vec<SwitchState>> {
    let mut sim = Simulator::new(chain.clone(), from, tau, solver)?;
    let mut states = Vec::new();
    for &ts in switches.iter().filter(|&&ts| ts > t0 + 1e-12) {
        sim.advance_to(ts - t0)?;
        states.push(SwitchState {
            t: ts,
            state: State::from_vector(sim.y()),
        });
    }
    Ok(states)
}

/// The first segments of some plans: their torques (the last one's end is
/// the switching time, still open), and the states at the candidate
/// switching times after the last one's start.
pub(super) struct Prefix {
    pub segments: Vec<Segment>,
    pub states: Vec<SwitchState>,
}

/// Every prefix of `k` segments from `start` on the grid: each torque of
/// `torques` from each state of the prefixes of `k - 1`.
pub(super) fn prefixes(
    chain: &Chain,
    start: &State,
    k: usize,
    torques: &[f64],
    switches: &[f64],
    solver: &crate::simulator::SolverOptions,
) -> Result<Vec<Prefix>> {
    let extend = |segments: &[Segment], t0: f64, from: &State, tau: f64| -> Result<Prefix> {
        let states = states_after(chain, (t0, from), tau, switches, solver)?;
        let mut segments = segments.to_vec();
        segments.push(Segment {
            start: t0,
            end: f64::NAN,
            torque: tau,
        });
        Ok(Prefix { segments, states })
    };
    let mut level: Vec<Prefix> = torques
        .iter()
        .map(|&tau| extend(&[], 0.0, start, tau))
        .collect::<Result<_>>()?;
    for _ in 1..k {
        let mut next = Vec::new();
        for p in &level {
            for s in &p.states {
                let mut done = p.segments.clone();
                done.last_mut().expect("a prefix has a segment").end = s.t;
                for &tau in torques {
                    next.push(extend(&done, s.t, &s.state, tau)?);
                }
            }
        }
        level = next;
    }
    Ok(level)
}

/// `count` random torques of a segment's grid ([`super::PlanOptions::random_firsts`]):
/// a sign of the range's at random, a magnitude log-uniform between the
/// grid's smallest and largest (as the grid spaces them), from the stream of
/// `seed`.
pub(super) fn random_torques(range: (f64, f64), count: usize, seed: u64) -> Vec<f64> {
    use rand::RngExt;
    let spans: Vec<(f64, f64, f64)> = [1.0, -1.0]
        .into_iter()
        .filter_map(|sign| {
            let m = magnitudes(sign, range, 2)?;
            Some((sign, m[0], m[1]))
        })
        .collect();
    if spans.is_empty() {
        return Vec::new();
    }
    // The plan search's own stream ("PLAN"), apart from the Monte Carlo's runs.
    let mut rng = crate::control::noise::rng_for(seed, 0x504C_414E);
    (0..count)
        .map(|_| {
            let (sign, a, b) = spans[rng.random_range(0..spans.len())];
            sign * (a.ln() + (b.ln() - a.ln()) * rng.random::<f64>()).exp()
        })
        .collect()
}

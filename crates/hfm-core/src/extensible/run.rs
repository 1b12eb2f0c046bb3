//! A whole run of a chain with extensible links: [`crate::run`] for a
//! scenario whose chain has an axial stiffness.

use super::{ExtensibleChain, ExtensibleSystem};
use crate::error::{Error, Result};
use crate::run::{EndReason, RunSummary, SampleClock, Scenario, Stop};
use crate::simulator::Simulator;
use crate::state::State;

/// One output sample of an extensible chain, from the dense output.
#[derive(Debug, Clone, Copy)]
pub struct ExtensibleSample<'a> {
    /// Time, s.
    pub t: f64,
    /// `[theta, s, omega, s']`.
    pub y: &'a [f64],
    /// The TCP's polar angle swept since the start, rad.
    pub phi: f64,
    /// Motor torque, N m.
    pub torque: f64,
}

impl ExtensibleSample<'_> {
    /// The TCP, m.
    pub fn tcp(&self, ext: &ExtensibleChain) -> [f64; 2] {
        ext.tcp(&self.y[..2 * ext.links()])
    }
    /// Kinetic energy, J.
    pub fn energy(&self, ext: &ExtensibleChain) -> f64 {
        ext.kinetic_energy(self.y)
    }
}

/// Validate `scenario` as a run of extensible links and build its chain and
/// start state `y0 = (theta, s, omega, s')` (the springs unstretched, at
/// rest). Pegs and torque plans are refused.
pub fn build(scenario: &Scenario) -> Result<(ExtensibleChain, Vec<f64>)> {
    let Some(ext) = ExtensibleChain::from_params(&scenario.chain)? else {
        return Err(Error::InvalidOption {
            field: "axial_stiffness",
            value: 0.0,
            requirement: "must be given for a chain with extensible links",
        });
    };
    if let Some(p) = scenario.obstacles.first() {
        return Err(Error::InvalidOption {
            field: "obstacle",
            value: p.radius,
            requirement: "extensible links among pegs are not modelled",
        });
    }
    if let Some(p) = &scenario.plan {
        return Err(Error::InvalidOption {
            field: "plan",
            value: p.segments.len() as f64,
            requirement: "extensible links run at a constant torque only",
        });
    }
    scenario.check_run()?;
    let n = ext.links();
    let state = State::from_lists(n, &scenario.theta0, &scenario.omega0)?;
    let y0 = ext.state(&state);
    Ok((ext, y0))
}

/// Run `scenario`, whose chain has extensible links ([`build`]), handing
/// every sample (the times `k dt` and the end) to `sink`.
pub fn run(
    scenario: &Scenario,
    mut sink: impl FnMut(&ExtensibleChain, &ExtensibleSample),
) -> Result<RunSummary> {
    let (ext, y0) = build(scenario)?;
    let tau = scenario.torque;
    let mut sim = ExtensibleSystem::simulator(ext.clone(), &y0, tau, &scenario.solver)?;
    let (t_end, first_cycle) = match scenario.stop {
        Stop::Duration { duration } => (duration, false),
        Stop::FirstCycle { max_duration } => (max_duration, true),
    };
    let mut clock = SampleClock::new(scenario.sample_interval);
    let mut emit = |sim: &mut Simulator<ExtensibleSystem>, until: f64, close: bool| {
        clock.due(until, close, |t| {
            let phi = sim.phi_at(t);
            let y = sim.dense_state(t);
            let sample = ExtensibleSample {
                t,
                y,
                phi,
                torque: tau,
            };
            sink(&ext, &sample);
        })
    };
    emit(&mut sim, 0.0, false);
    let (mut reason, mut end) = if first_cycle {
        (EndReason::MaxDuration, t_end)
    } else {
        (EndReason::Duration, t_end)
    };
    while sim.t() < t_end {
        sim.step(t_end)?;
        if first_cycle {
            if let Some(tc) = sim.first_cycle_in_step(tau.signum()) {
                (reason, end) = (EndReason::FirstCycle, tc);
                break;
            }
        }
        let t = sim.t();
        emit(&mut sim, t, false);
    }
    let count = emit(&mut sim, end, true);
    Ok(RunSummary::at_end(&mut sim, reason, end, count, None))
}

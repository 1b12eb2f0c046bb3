//! A whole run: a scenario in, samples and a summary out.

use crate::contact::{ContactModel, ContactState, Peg, Pegs};
use crate::dynamics::kinematics::{dissipated_power, kinetic_energy, polar, tcp};
use crate::error::{Error, Result};
use crate::integrate::Mechanical;
use crate::integrate::Stats;
use crate::model::{Chain, ChainParams};
use crate::simulator::{Simulator, SolverOptions, Switch, TcpPolar};
use crate::state::State;

/// When a run stops.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "kebab-case", tag = "until"))]
pub enum Stop {
    /// After a fixed time, s.
    Duration {
        /// Simulated time, s.
        duration: f64,
    },
    /// At the end of the first cycle (MODEL.md): the TCP's polar angle has
    /// advanced by 2 pi in the direction of the torque; at the latest after
    /// `max_duration` (s).
    FirstCycle {
        /// Give up after this simulated time, s.
        max_duration: f64,
    },
}

impl Default for Stop {
    fn default() -> Self {
        Stop::Duration { duration: 0.5 }
    }
}

/// Why a run ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "kebab-case"))]
pub enum EndReason {
    /// The requested duration elapsed.
    Duration,
    /// The first cycle ended.
    FirstCycle,
    /// A first-cycle run reached its time cap without completing the cycle.
    MaxDuration,
}

/// Everything one run needs: the chain, its start, the input, when to stop,
/// how to integrate and how often to sample.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Scenario {
    /// The chain (defaults: the paper's rig).
    pub chain: ChainParams,
    /// Start angles, rad (one value: all links).
    pub theta0: Vec<f64>,
    /// Start rates, rad/s (one value: all links).
    pub omega0: Vec<f64>,
    /// Constant motor torque, N m (positive: counter-clockwise).
    pub torque: f64,
    /// When to stop.
    pub stop: Stop,
    /// Sampling interval of the output, s.
    pub sample_interval: f64,
    /// Integrator options.
    pub solver: SolverOptions,
    /// Pegs around the chain ([`crate::contact`]; none by default).
    #[cfg_attr(
        feature = "serde",
        serde(default, skip_serializing_if = "Vec::is_empty")
    )]
    pub obstacles: Vec<Peg>,
    /// The contact law between the links and the pegs.
    #[cfg_attr(feature = "serde", serde(default))]
    pub contact: ContactModel,
    /// A torque plan instead of the constant `torque`
    /// ([`crate::analysis::plan`]): its torques switched at its segments'
    /// starts, the last one held; for a run of a duration.
    #[cfg_attr(
        feature = "serde",
        serde(default, skip_serializing_if = "Option::is_none")
    )]
    pub plan: Option<crate::analysis::plan::TorquePlan>,
}

impl Default for Scenario {
    fn default() -> Self {
        Self {
            chain: ChainParams::default(),
            theta0: vec![0.0],
            omega0: vec![0.0],
            torque: crate::control::spec::DEFAULT_TORQUE,
            stop: Stop::default(),
            sample_interval: 1e-3,
            solver: SolverOptions::default(),
            obstacles: Vec::new(),
            contact: ContactModel::default(),
            plan: None,
        }
    }
}

/// One output sample, computed from the dense output.
#[derive(Debug, Clone, Copy)]
pub struct Sample<'a> {
    /// Time, s.
    pub t: f64,
    /// `[theta, omega]`.
    pub y: &'a [f64],
    /// Polar angle swept since the start, rad.
    pub phi: f64,
    /// Motor torque, N m.
    pub torque: f64,
    /// The contacts with the pegs, for a chain among pegs.
    pub contact: Option<ContactState>,
}

impl Sample<'_> {
    /// The TCP, m.
    pub fn tcp(&self, chain: &Chain) -> [f64; 2] {
        tcp(chain, &self.y[..chain.links()])
    }
    /// TCP radius, m.
    pub fn r(&self, chain: &Chain) -> f64 {
        polar(self.tcp(chain)).0
    }
    /// Kinetic energy, J.
    pub fn energy(&self, chain: &Chain) -> f64 {
        let n = chain.links();
        kinetic_energy(chain, &self.y[..n], &self.y[n..])
    }
    /// Dissipated power, W.
    pub fn dissipation(&self, chain: &Chain) -> f64 {
        dissipated_power(chain, &self.y[chain.links()..])
    }
}

/// The summary of a run.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct RunSummary {
    /// Why it ended.
    pub end_reason: EndReason,
    /// End time, s.
    pub end_time: f64,
    /// Integrator counters.
    pub stats: Stats,
    /// Method at the end of the run.
    pub method: String,
    /// When the automatic method first switched to the implicit one, s.
    pub switched_at: Option<f64>,
    /// Every switch of the automatic method, in order.
    pub switches: Vec<Switch>,
    /// Samples emitted.
    pub samples: u64,
    /// TCP at the end, m.
    pub tcp_end: [f64; 2],
    /// Polar angle swept at the end, rad.
    pub phi_end: f64,
    /// What the pegs did, for a chain among pegs.
    #[cfg_attr(
        feature = "serde",
        serde(default, skip_serializing_if = "Option::is_none")
    )]
    pub contacts: Option<ContactSummary>,
}

impl RunSummary {
    /// The summary of the run of `sim` that ended at `end` (s) for
    /// `reason`, with `samples` emitted.
    pub(crate) fn at_end<S: Mechanical + TcpPolar>(
        sim: &mut Simulator<S>,
        reason: EndReason,
        end: f64,
        samples: u64,
        contacts: Option<ContactSummary>,
    ) -> Self {
        let phi_end = sim.phi_at(end);
        let (sys, y_end) = sim.dense_with_system(end);
        let tcp_end = sys.tcp_at(y_end);
        Self {
            end_reason: reason,
            end_time: end,
            stats: sim.stats(),
            method: sim.method_name().to_string(),
            switched_at: sim.switched_at(),
            switches: sim.switches().to_vec(),
            samples,
            tcp_end,
            phi_end,
            contacts,
        }
    }
}

/// What the pegs did during a run.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct ContactSummary {
    /// How many times a link began to touch a peg (per link-peg pair, at
    /// the ends of the steps, which end where a contact begins).
    pub events: u64,
    /// The largest normal force at a step's end, N.
    pub max_force: f64,
    /// The largest penetration at a step's end, m.
    pub max_penetration: f64,
}

impl Scenario {
    /// The chain among its pegs and the start state, checked (no link
    /// inside a peg); the input, the stop and the solver are not checked.
    pub fn chain_and_start(&self) -> Result<(Chain, State)> {
        self.chain_and_start_of(Chain::new(&self.chain)?)
    }

    /// [`Scenario::chain_and_start`] for the analyses that also trace
    /// extensible links ([`Chain::new_with_axial`]).
    pub fn chain_and_start_with_axial(&self) -> Result<(Chain, State)> {
        self.chain_and_start_of(Chain::new_with_axial(&self.chain)?)
    }

    fn chain_and_start_of(&self, chain: Chain) -> Result<(Chain, State)> {
        let chain = chain.with_obstacles(&self.obstacles, self.contact)?;
        let state = State::from_lists(chain.links(), &self.theta0, &self.omega0)?;
        if let Some(mut pegs) = Pegs::of(&chain) {
            pegs.check_start_state(&state.theta)?;
        }
        Ok((chain, state))
    }

    /// Validate the scenario and build its chain and start state.
    pub fn build(&self) -> Result<(Chain, State)> {
        let (chain, state) = self.chain_and_start()?;
        self.check_run()?;
        Ok((chain, state))
    }

    /// Validate everything but the chain and its start: the input, the stop,
    /// the sampling and the solver.
    pub fn check_run(&self) -> Result<()> {
        if !self.torque.is_finite() {
            return Err(Error::InvalidOption {
                field: "torque",
                value: self.torque,
                requirement: "must be finite (N m)",
            });
        }
        if !(self.sample_interval.is_finite() && self.sample_interval > 0.0) {
            return Err(Error::InvalidOption {
                field: "sample_interval",
                value: self.sample_interval,
                requirement: "must be positive and finite (s)",
            });
        }
        let (field, t) = match self.stop {
            Stop::Duration { duration } => ("duration", duration),
            Stop::FirstCycle { max_duration } => ("max_duration", max_duration),
        };
        if !(t.is_finite() && t > 0.0) {
            return Err(Error::InvalidOption {
                field,
                value: t,
                requirement: "must be positive and finite (s)",
            });
        }
        if t / self.sample_interval > 1e8 {
            return Err(Error::InvalidOption {
                field: "sample_interval",
                value: self.sample_interval,
                requirement: "gives more than 1e8 samples for the run; choose a longer interval",
            });
        }
        if let Some(p) = &self.plan {
            p.validate((f64::NEG_INFINITY, f64::INFINITY))?;
            if matches!(self.stop, Stop::FirstCycle { .. }) {
                return Err(Error::InvalidOption {
                    field: "plan",
                    value: p.segments.len() as f64,
                    requirement: "a plan runs for a duration, not to the end of a first cycle",
                });
            }
        }
        if matches!(self.stop, Stop::FirstCycle { .. }) && self.torque == 0.0 {
            return Err(Error::InvalidOption {
                field: "torque",
                value: 0.0,
                requirement: "must be non-zero to end a first cycle (its sign gives the direction)",
            });
        }
        self.solver.validate()
    }
}

/// The output samples' times `k dt`.
pub(crate) struct SampleClock {
    dt: f64,
    samples: u64,
    last_emitted: f64,
}

impl SampleClock {
    pub(crate) fn new(dt: f64) -> Self {
        Self {
            dt,
            samples: 0,
            last_emitted: f64::NEG_INFINITY,
        }
    }

    /// Hand `emit` the times `k dt` not yet emitted up to `until`; one within
    /// rounding of `until` is taken at `until` itself. With `close`, `until`
    /// is the end of the run and is emitted if no sample fell on it. Returns
    /// the number of samples emitted so far.
    pub(crate) fn due(&mut self, until: f64, close: bool, mut emit: impl FnMut(f64)) -> u64 {
        let dt = self.dt;
        loop {
            let ts = self.samples as f64 * dt;
            if ts > until + 1e-9 * dt {
                break;
            }
            self.last_emitted = ts.min(until);
            emit(self.last_emitted);
            self.samples += 1;
        }
        if close && self.last_emitted < until - 1e-9 * dt {
            self.last_emitted = until;
            emit(until);
            self.samples += 1;
        }
        self.samples
    }
}

/// Run `scenario`, handing every sample to `sink`: the times `k dt` from 0
/// to the end inclusive, and the end itself when it falls between two.
pub fn run(scenario: &Scenario, sink: impl FnMut(&Chain, &Sample)) -> Result<RunSummary> {
    let (chain, state) = scenario.build()?;
    run_chain(chain, &state, scenario, sink)
}

/// [`run`] with an already built chain and start state; the scenario's
/// chain and start fields are ignored.
pub fn run_chain(
    chain: Chain,
    state: &State,
    scenario: &Scenario,
    mut sink: impl FnMut(&Chain, &Sample),
) -> Result<RunSummary> {
    let mut probe = Pegs::of(&chain);
    let mut touching = vec![false; probe.as_ref().map_or(0, |p| p.pegs().len() * chain.links())];
    let mut contacts = probe.as_ref().map(|_| ContactSummary::default());
    // A plan: its first torque, then each switch (time, torque) in order.
    let (tau0, switches): (f64, Vec<(f64, f64)>) = match &scenario.plan {
        Some(p) => (
            p.segments[0].torque,
            p.segments[1..]
                .iter()
                .map(|s| (s.start, s.torque))
                .collect(),
        ),
        None => (scenario.torque, Vec::new()),
    };
    let mut next_switch = 0;
    let mut sim = Simulator::new(chain, state, tau0, &scenario.solver)?;
    let dt = scenario.sample_interval;
    let (t_end, first_cycle) = match scenario.stop {
        Stop::Duration { duration } => (duration, false),
        Stop::FirstCycle { max_duration } => (max_duration, true),
    };
    let sign = scenario.torque.signum();
    let mut clock = SampleClock::new(dt);
    let mut emit = |sim: &mut Simulator, probe: &mut Option<Pegs>, until: f64, close: bool| {
        clock.due(until, close, |t| emit_sample(sim, probe, t, &mut sink))
    };
    emit(&mut sim, &mut probe, 0.0, false);
    let mut reason = if first_cycle {
        EndReason::MaxDuration
    } else {
        EndReason::Duration
    };
    let mut end = t_end;
    while sim.t() < t_end {
        let limit = switches.get(next_switch).map_or(t_end, |s| s.0.min(t_end));
        sim.step(limit)?;
        if first_cycle {
            if let Some(tc) = sim.first_cycle_in_step(sign) {
                reason = EndReason::FirstCycle;
                end = tc;
                break;
            }
        }
        if let (Some(p), Some(c)) = (probe.as_mut(), contacts.as_mut()) {
            let y = sim.y();
            let n = y.len() / 2;
            let st = p.touching_into(&y[..n], &y[n..], &mut touching);
            c.events += st.onsets;
            c.max_force = c.max_force.max(st.state.max_force);
            c.max_penetration = c.max_penetration.max(st.state.max_penetration);
        }
        let t = sim.t();
        emit(&mut sim, &mut probe, t, false);
        if let Some(&(ts, tau)) = switches.get(next_switch).filter(|s| t >= s.0) {
            debug_assert!(t == ts || ts >= t_end, "a step ends at its switch");
            sim.set_torque(tau)?;
            next_switch += 1;
        }
    }
    let count = emit(&mut sim, &mut probe, end, true);
    Ok(RunSummary::at_end(&mut sim, reason, end, count, contacts))
}

fn emit_sample(
    sim: &mut Simulator,
    probe: &mut Option<Pegs>,
    t: f64,
    sink: &mut impl FnMut(&Chain, &Sample),
) {
    let phi = sim.phi_at(t);
    let torque = sim.torque();
    let (chain, y) = sim.dense_view(t);
    let n = chain.links();
    let contact = probe.as_mut().map(|p| p.state(&y[..n], &y[n..]));
    sink(
        chain,
        &Sample {
            t,
            y,
            phi,
            torque,
            contact,
        },
    );
}

//! Closed-loop control (paper Sec. IV and VI, Fig. 8): a controller interface,
//! the paper's radial PID ([`pid`]), and a sampled-data loop in which the
//! plant is integrated exactly between control ticks under a zero-order hold
//! (or a torque pulse inside each tick), with parameter error and noise
//! ([`noise`]).

pub mod evaluate;
pub mod monitor;
pub mod montecarlo;
pub mod noise;
pub mod pid;
pub mod pivot;
pub mod plan;
pub mod results;
pub mod spec;

use crate::analysis::path::{held_by_peg, PathRecorder};
use crate::analysis::CyclePath;
use crate::dynamics::kinematics::{polar, tcp, wrap_angle};
use crate::error::{Error, Result};
use crate::model::Chain;
use crate::simulator::{Simulator, SolverOptions};
use crate::state::State;
use noise::{gauss, Rng, Uncertainty};

pub use pid::{Gains, RadialPid};

/// Convergence threshold of the loop on `|r - r_d|`, m: the paper's "within
/// 2 mm" (Sec. VI).
pub const DEFAULT_THRESHOLD: f64 = 2e-3;
/// The polar angle (deg swept from the start) where the radial error of a
/// loop is reported when no target gives one: late in the first half-turn,
/// after the paper's loop has closed (about 130 deg, Fig. 8).
pub const DEFAULT_WATCH_DEG: f64 = 150.0;
/// Sample spacing of a desired path (m): fine enough that the PID's
/// interpolated desired radius errs far below the noise (2e-5 m against the
/// 0.5 mm mocap noise); every front-end traces desired paths with it.
pub const DESIRED_SPACING: f64 = 2e-5;

/// What the controller sees at a tick.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Measurement {
    /// Time of the measurement, s.
    pub t: f64,
    /// Measured TCP, m.
    pub tcp: [f64; 2],
    /// Measured radius, m.
    pub r: f64,
    /// Measured polar angle swept since the start, rad (unwrapped tick to tick).
    pub phi: f64,
}

/// A discrete-time controller: measurement in, torque out.
pub trait Controller {
    /// Forget the past (integrators, last error).
    fn reset(&mut self);
    /// The torque to hold until the next tick (N m), with the desired radius
    /// and the error when the controller has them (for logging).
    fn update(&mut self, m: &Measurement) -> (f64, Option<f64>, Option<f64>);
}

/// The open loop: always `tau0`.
#[derive(Debug, Clone, Copy)]
pub struct OpenLoop {
    /// The torque, N m.
    pub tau0: f64,
}

impl Controller for OpenLoop {
    fn reset(&mut self) {}
    fn update(&mut self, _m: &Measurement) -> (f64, Option<f64>, Option<f64>) {
        (self.tau0, None, None)
    }
}

/// Default pulse width of [`Actuation::Impulse`], s (a quarter of the
/// default 250 Hz period).
pub const DEFAULT_PULSE_WIDTH: f64 = 1e-3;

/// How a tick's command reaches the motor.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub enum Actuation {
    /// The command is held for the whole tick (zero-order hold).
    Continuous,
    /// The paper's torque impulses: the correction `tau - tau0` is applied as
    /// a pulse of `width` seconds at the start of the tick, scaled by
    /// `period / width` so it carries the same angular impulse (clamped to the
    /// torque limit, which cuts corrections above `tau_max width / period`);
    /// `tau0` holds for the rest of the tick.
    Impulse {
        /// Pulse width, s (at most one period).
        width: f64,
    },
}

impl Actuation {
    /// The torque of a tick at `t` of a loop at `rate` Hz whose command is
    /// `command` (feed-forward `tau0`, limit `tau_max`), as (until, torque)
    /// segments, `until = INFINITY` meaning "until the next tick": the
    /// command held, or the pulse of the correction scaled by
    /// `period / width` (clamped) up to `t + width`, then `tau0`.
    pub fn segments(
        &self,
        t: f64,
        command: f64,
        tau0: f64,
        tau_max: f64,
        rate: f64,
    ) -> [(f64, f64); 2] {
        match *self {
            Actuation::Continuous => [(f64::INFINITY, command), (f64::INFINITY, command)],
            Actuation::Impulse { width } => {
                let period = 1.0 / rate;
                // The motor's limit holds for the pulse too.
                let pulse = (tau0 + (command - tau0) * period / width).clamp(-tau_max, tau_max);
                [(t + width, pulse), (f64::INFINITY, tau0)]
            }
        }
    }
}

/// Options of the sampled-data loop.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct LoopOptions {
    /// Control rate, Hz (the paper: 250).
    pub rate: f64,
    /// Measurement delay, whole ticks.
    pub delay_ticks: usize,
    /// How the command is applied.
    pub actuation: Actuation,
    /// Torque limit of the motor, N m.
    pub tau_max: f64,
    /// End the run after the first cycle (true) or after `duration`.
    pub until_first_cycle: bool,
    /// Duration, or cap of a first cycle, s.
    pub duration: f64,
    /// Integrator options.
    pub solver: SolverOptions,
    /// Record the plant's TCP path from the dense output, at most this far
    /// between samples (m); `None`: ticks only.
    pub path_spacing: Option<f64>,
}

impl Default for LoopOptions {
    fn default() -> Self {
        Self {
            rate: 250.0,
            delay_ticks: 0,
            actuation: Actuation::Continuous,
            tau_max: 1.0,
            until_first_cycle: true,
            duration: 60.0,
            solver: SolverOptions::default(),
            path_spacing: None,
        }
    }
}

/// One logged control tick (the state is the plant's true one at the tick).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Tick {
    /// Time, s.
    pub t: f64,
    /// True TCP, m.
    pub tcp: [f64; 2],
    /// True radius, m.
    pub r: f64,
    /// True polar angle swept, rad.
    pub phi: f64,
    /// What the controller measured.
    pub measured: Measurement,
    /// Desired radius at the measured angle, m.
    pub r_desired: Option<f64>,
    /// The controller's error, m.
    pub error: Option<f64>,
    /// Commanded torque, N m.
    pub command: f64,
    /// Mean torque applied over the tick (with noise), N m.
    pub applied: f64,
}

/// Where the plant passed the polar angle of a watched point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Passage {
    /// Time, s.
    pub t: f64,
    /// TCP there, m.
    pub tcp: [f64; 2],
}

/// The record of a loop run.
#[derive(Debug, Clone, PartialEq)]
pub struct LoopRecord {
    /// Every tick.
    pub ticks: Vec<Tick>,
    /// Passage of the watched polar angle, if any.
    pub passage: Option<Passage>,
    /// Whether the first cycle completed.
    pub completed: bool,
    /// The plant's TCP path sampled from the dense output (if asked for).
    pub path: Option<CyclePath>,
}

impl LoopOptions {
    /// Check the loop, naming the bad field: the rate, the torque limit and
    /// the duration positive and finite, a pulse no longer than a period.
    pub fn validate(&self) -> Result<()> {
        for (field, v, requirement) in [
            ("rate", self.rate, "must be positive and finite (Hz)"),
            ("tau_max", self.tau_max, "must be positive and finite (N m)"),
            ("duration", self.duration, "must be positive and finite (s)"),
        ] {
            if !(v.is_finite() && v > 0.0) {
                return Err(Error::InvalidOption {
                    field,
                    value: v,
                    requirement,
                });
            }
        }
        // Every tick is recorded: rate x duration of them.
        let ticks = (self.rate * self.duration).ceil() + 1.0;
        crate::resources::within_limit("rate", self.rate, ticks * crate::resources::TICK_BYTES)?;
        if let Actuation::Impulse { width } = self.actuation {
            if !(width > 0.0 && width <= 1.0 / self.rate) {
                return Err(Error::InvalidRelation {
                    field: "pulse_width",
                    value: width,
                    requirement: "must lie in (0, 1/rate] s at",
                    other: "rate",
                    bound: self.rate,
                });
            }
        }
        Ok(())
    }
}

/// Run `controller` on `plant` from `start` at `opts.rate`. The controller
/// sees the TCP with the noise of `uncertainty` (drawn from `rng`), delayed by
/// `opts.delay_ticks`; the applied torque carries the torque noise. If
/// `watch` is given (a polar angle swept, rad, signed like the motion), the
/// exact passage of the plant's TCP through that angle is located.
#[allow(clippy::too_many_arguments)]
pub fn run_loop(
    plant: &Chain,
    start: &State,
    controller: &mut dyn Controller,
    tau0: f64,
    uncertainty: &Uncertainty,
    rng: &mut Rng,
    watch: Option<f64>,
    opts: &LoopOptions,
) -> Result<LoopRecord> {
    opts.validate()?;
    uncertainty.validate()?;
    let n = plant.links();
    let sign = if tau0 < 0.0 { -1.0 } else { 1.0 };
    let mut sim = Simulator::new(plant.clone(), start, tau0, &opts.solver)?;
    controller.reset();
    let sigma = uncertainty.measurement_noise;
    let sigma_abs = uncertainty.measurement_noise_abs;
    let mut history: Vec<Measurement> = Vec::new();
    let mut ticks = Vec::new();
    let mut passage = None;
    let (mut raw_prev, mut phi_meas) = (polar(tcp(plant, &start.theta)).1, 0.0);
    let mut k: u64 = 0;
    let mut completed = false;
    let (mut pegs, mut rested) = (crate::contact::Pegs::of(plant), false);
    let mut recorder = opts
        .path_spacing
        .map(|ds| PathRecorder::new(&sim, tau0, ds));
    loop {
        let t = k as f64 / opts.rate;
        let y = sim.y();
        let p = tcp(plant, &y[..n]);
        let mut noisy = p;
        for c in noisy.iter_mut() {
            *c = *c * (1.0 + sigma * gauss(rng)) + sigma_abs * gauss(rng);
        }
        let (r_m, raw) = polar(noisy);
        phi_meas += wrap_angle(raw - raw_prev);
        raw_prev = raw;
        history.push(Measurement {
            t,
            tcp: noisy,
            r: r_m,
            phi: phi_meas,
        });
        let seen = history[history.len().saturating_sub(1 + opts.delay_ticks)];
        let (command, r_desired, error) = controller.update(&seen);
        let command = command.clamp(-opts.tau_max, opts.tau_max);
        let factor = 1.0 + uncertainty.torque_noise * gauss(rng);
        let applied = command * factor;
        ticks.push(Tick {
            t,
            tcp: p,
            r: p[0].hypot(p[1]),
            phi: sim.phi(),
            measured: seen,
            r_desired,
            error,
            command,
            applied,
        });
        if completed || rested || t >= opts.duration {
            break;
        }
        let t_next = (k + 1) as f64 / opts.rate;
        let [(end_first, first), (_, then)] =
            opts.actuation
                .segments(t, command, tau0, opts.tau_max, opts.rate);
        let segments = [
            (end_first.min(t_next), first * factor),
            (t_next, then * factor),
        ];
        for (until, torque) in segments {
            sim.set_torque(torque)?;
            while sim.t() < until {
                sim.step(until)?;
                if passage.is_none() {
                    if let Some(a) = watch {
                        if let Some(tp) = sim.angle_in_step(sign, sign * a) {
                            let (c, yd) = sim.dense_view(tp);
                            passage = Some(Passage {
                                t: tp,
                                tcp: tcp(c, &yd[..n]),
                            });
                        }
                    }
                }
                let end = if opts.until_first_cycle && !completed {
                    sim.first_cycle_in_step(sign)
                } else {
                    None
                };
                if let Some(rec) = recorder.as_mut() {
                    if !completed {
                        let until = end.unwrap_or(sim.t());
                        rec.record_step(&mut sim, until);
                    }
                }
                if end.is_some() {
                    completed = true;
                }
            }
        }
        // Among pegs a first cycle may never end: a chain at rest against a
        // peg has stopped, and its run ends there (as its traced path does).
        if opts.until_first_cycle && !completed {
            rested = held_by_peg(pegs.as_mut(), sim.y());
        }
        k += 1;
    }
    let path = recorder.map(|r| r.finish(completed));
    Ok(LoopRecord {
        ticks,
        passage,
        completed,
        path,
    })
}

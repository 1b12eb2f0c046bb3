//! The spec of a control job - the feed-forward torque (a constant, or the
//! reach solver's for a target), the radial PID, the sampled-data loop, the
//! uncertainty - with the one home of its defaults, its validation by field
//! name, and its resolution into the core's [`ControlScenario`] (one run
//! beside the open loop) or [`MonteCarlo`] (repeated runs). The CLI's
//! `control` and `montecarlo` and the Python package build these specs, so
//! that they run the same computation on the same defaults.

use super::evaluate::ControlScenario;
use super::montecarlo::{Mode, MonteCarlo, TargetWatch};
use super::noise::Uncertainty;
use super::pid::{Gains, DEFAULT_ENGAGE_ANGLE, DEFAULT_HOLD_ANGLE};
use super::{LoopOptions, DEFAULT_THRESHOLD, DEFAULT_WATCH_DEG, DESIRED_SPACING};
use crate::analysis::path::start_polar;
use crate::analysis::reach::validate_target;
use crate::analysis::TraceOptions;
use crate::analysis::{reach, trace, CyclePath, Nearest, ReachOptions, ReachResult, Solution};
use crate::dynamics::kinematics::polar;
use crate::error::{Error, Result};
use crate::model::Chain;
use crate::state::State;
use std::f64::consts::TAU;

/// The default feed-forward torque, N m (the core's default scenario torque).
pub const DEFAULT_TORQUE: f64 = 0.05;
/// The torque range searched for a target's feed-forward torque, N m (the
/// reach solver's default).
pub const DEFAULT_REACH_RANGE: (f64, f64) = crate::analysis::reach::DEFAULT_TORQUE_RANGE;
/// Default number of Monte-Carlo runs (the paper's 50).
pub const DEFAULT_RUNS: usize = 50;
/// Default step of the Monte-Carlo bands, deg of swept polar angle.
pub const DEFAULT_PHI_STEP_DEG: f64 = 1.0;

/// Where the feed-forward torque comes from.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "lowercase"))]
pub enum FeedForward {
    /// A constant torque, N m (positive: counter-clockwise).
    Torque(f64),
    /// The torque whose nominal first cycle passes through this point (m),
    /// from the reach solver (earliest arrival).
    Target([f64; 2]),
}

/// A closed-loop job: the controller, the loop and the uncertainty.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(default, deny_unknown_fields))]
pub struct ControlSpec {
    /// The feed-forward torque.
    pub feed_forward: FeedForward,
    /// Torque whose nominal path is the desired path, N m (`None`: the
    /// feed-forward torque).
    pub desired_torque: Option<f64>,
    /// PID gains.
    pub gains: Gains,
    /// Swept angle from which the PID acts, rad.
    pub engage_angle: f64,
    /// Swept angle from which the PID holds its command, rad.
    pub hold_angle: f64,
    /// Convergence threshold on `|r - r_d|`, m.
    pub threshold: f64,
    /// Swept angle where the radial error is reported without a target, rad.
    pub watch_angle: f64,
    /// The sampled-data loop.
    pub loop_options: LoopOptions,
    /// Parameter error and noise.
    pub uncertainty: Uncertainty,
    /// Seed of the perturbation and the noise.
    pub seed: u64,
    /// Torque range searched for a target, N m.
    pub reach_range: (f64, f64),
    /// Cap of a first cycle of the reach solver, s.
    pub reach_max_duration: f64,
}

impl Default for ControlSpec {
    fn default() -> Self {
        Self {
            feed_forward: FeedForward::Torque(DEFAULT_TORQUE),
            desired_torque: None,
            gains: Gains::DEFAULT,
            engage_angle: DEFAULT_ENGAGE_ANGLE,
            hold_angle: DEFAULT_HOLD_ANGLE,
            threshold: DEFAULT_THRESHOLD,
            watch_angle: DEFAULT_WATCH_DEG.to_radians(),
            loop_options: LoopOptions::default(),
            uncertainty: Uncertainty::default(),
            seed: 0,
            reach_range: DEFAULT_REACH_RANGE,
            reach_max_duration: ReachOptions::default().max_duration,
        }
    }
}

/// An [`Error::InvalidOption`] for `field`.
pub(super) fn invalid(field: &'static str, value: f64, requirement: &'static str) -> Result<()> {
    Err(Error::InvalidOption {
        field,
        value,
        requirement,
    })
}

fn relation(
    field: &'static str,
    value: f64,
    requirement: &'static str,
    (other, bound): (&'static str, f64),
) -> Result<()> {
    Err(Error::InvalidRelation {
        field,
        value,
        requirement,
        other,
        bound,
    })
}

impl ControlSpec {
    /// Check every field, naming the first bad one (the CLI maps the field to
    /// its flag, Python to its keyword). Angles are named in words, not in
    /// a unit, since the front-ends take them in degrees.
    pub fn validate(&self) -> Result<()> {
        match self.feed_forward {
            FeedForward::Torque(t) if !(t.is_finite() && t != 0.0) => {
                invalid(
                    "torque",
                    t,
                    "must be non-zero and finite (N m; its sign gives the direction)",
                )?;
            }
            FeedForward::Target(p) => validate_target(p)?,
            FeedForward::Torque(_) => {}
        }
        if let Some(d) = self.desired_torque {
            if !(d.is_finite() && d != 0.0) {
                invalid("desired_torque", d, "must be non-zero and finite (N m)")?;
            }
            if let FeedForward::Torque(t) = self.feed_forward {
                if d.signum() != t.signum() {
                    relation("desired_torque", d, "must have the sign of", ("torque", t))?;
                }
            }
        }
        for (field, v, requirement) in [
            (
                "kp",
                self.gains.kp,
                "must be non-negative and finite (N m/m)",
            ),
            (
                "ki",
                self.gains.ki,
                "must be non-negative and finite (N m/(m s))",
            ),
            (
                "kd",
                self.gains.kd,
                "must be non-negative and finite (N m s/m)",
            ),
        ] {
            if !(v.is_finite() && v >= 0.0) {
                invalid(field, v, requirement)?;
            }
        }
        if !(self.engage_angle.is_finite() && self.engage_angle >= 0.0) {
            invalid(
                "engage_angle",
                self.engage_angle,
                "must be non-negative and finite",
            )?;
        }
        if self.hold_angle.is_nan() || self.hold_angle <= self.engage_angle {
            relation(
                "hold_angle",
                self.hold_angle,
                "must lie above",
                ("engage_angle", self.engage_angle),
            )?;
        }
        if self.hold_angle > TAU {
            invalid(
                "hold_angle",
                self.hold_angle,
                "must be at most one turn (2 pi rad = 360 deg)",
            )?;
        }
        if !(self.threshold.is_finite() && self.threshold > 0.0) {
            invalid(
                "threshold",
                self.threshold,
                "must be positive and finite (m)",
            )?;
        }
        if !(self.watch_angle.is_finite() && self.watch_angle > 0.0 && self.watch_angle <= TAU) {
            invalid(
                "watch_angle",
                self.watch_angle,
                "must lie in (0, one turn] (2 pi rad = 360 deg)",
            )?;
        }
        self.uncertainty.validate()?;
        let lo = &self.loop_options;
        lo.validate()?;
        if let FeedForward::Torque(t) = self.feed_forward {
            if t.abs() > lo.tau_max {
                relation("torque", t, "exceeds", ("tau_max", lo.tau_max))?;
            }
        }
        if let Some(d) = self.desired_torque.filter(|d| d.abs() > lo.tau_max) {
            relation("desired_torque", d, "exceeds", ("tau_max", lo.tau_max))?;
        }
        if !(self.reach_max_duration.is_finite() && self.reach_max_duration > 0.0) {
            invalid(
                "reach_max_duration",
                self.reach_max_duration,
                "must be positive and finite (s)",
            )?;
        }
        lo.solver.validate()
    }

    /// Resolve the feed-forward torque, the desired torque and the watched
    /// angle on `chain` from `start`; a target that no torque of the range
    /// reaches gives `Ok(Err(..))` with the reach solver's reason.
    pub fn prepare(
        &self,
        chain: &Chain,
        start: &State,
    ) -> Result<std::result::Result<Prepared, Unreachable>> {
        self.validate()?;
        let (tau0, reach_solution) = match self.feed_forward {
            FeedForward::Torque(t) => (t, None),
            FeedForward::Target(target) => {
                let opts = ReachOptions {
                    torque_range: self.reach_range,
                    solver: self.loop_options.solver,
                    max_duration: self.reach_max_duration,
                    ..ReachOptions::default()
                };
                match reach(chain, std::slice::from_ref(start), target, &opts)? {
                    ReachResult::Reached(sols) => {
                        let best = sols
                            .into_iter()
                            .min_by(|a, b| a.time.total_cmp(&b.time))
                            .expect("a reached target has a solution");
                        (best.torque, Some(best))
                    }
                    ReachResult::Unreachable { reason, nearest } => {
                        return Ok(Err(Unreachable { reason, nearest }))
                    }
                }
            }
        };
        let tau_max = self.loop_options.tau_max;
        if tau0.abs() > tau_max {
            return Err(Error::InvalidOption {
                field: "tau_max",
                value: tau_max,
                requirement: "is below the feed-forward torque the target needs (N m)",
            });
        }
        let desired = match self.desired_torque {
            Some(d) if d.signum() != tau0.signum() => {
                return Err(Error::InvalidOption {
                    field: "desired_torque",
                    value: d,
                    requirement: "must have the sign of the feed-forward torque the target needs",
                })
            }
            Some(d) => d,
            None => tau0,
        };
        // The target's polar angle swept from the start in the direction of
        // motion, as `evaluate` computes it.
        let watch = match self.feed_forward {
            FeedForward::Target(t) => {
                let a0 = start_polar(chain, start).1;
                (tau0.signum() * (polar(t).1 - a0)).rem_euclid(TAU)
            }
            FeedForward::Torque(_) => self.watch_angle,
        };
        Ok(Ok(Prepared {
            tau0,
            reach: reach_solution,
            desired,
            watch,
        }))
    }

    /// The target, if the feed-forward comes from one.
    pub fn target(&self) -> Option<[f64; 2]> {
        match self.feed_forward {
            FeedForward::Target(t) => Some(t),
            FeedForward::Torque(_) => None,
        }
    }

    /// One closed-loop run beside the open loop ([`super::evaluate::evaluate`]).
    pub fn scenario(&self, chain: &Chain, start: &State, p: &Prepared) -> ControlScenario {
        ControlScenario {
            nominal: chain.clone(),
            start: start.clone(),
            tau0: p.tau0,
            desired_torque: p.desired,
            gains: self.gains,
            engage_angle: self.engage_angle,
            hold_angle: self.hold_angle,
            uncertainty: self.uncertainty,
            seed: self.seed,
            loop_options: self.loop_options,
            target: self.target(),
            watch_angle: Some(self.watch_angle),
            threshold: self.threshold,
        }
    }

    /// A Monte-Carlo study of `runs` runs, open or closed loop, with bands
    /// every `phi_step` rad of swept angle.
    pub fn monte_carlo(
        &self,
        chain: &Chain,
        start: &State,
        p: &Prepared,
        mc: &MonteCarloSpec,
    ) -> Result<MonteCarlo> {
        mc.validate()?;
        let mode = if mc.closed {
            Mode::Closed {
                gains: self.gains,
                desired: desired_path(chain, start, p.desired, &self.loop_options)?,
                engage_angle: self.engage_angle,
                hold_angle: self.hold_angle,
            }
        } else {
            Mode::Open
        };
        Ok(MonteCarlo {
            runs: mc.runs,
            seed: self.seed,
            uncertainty: self.uncertainty,
            tau0: p.tau0,
            mode,
            loop_options: self.loop_options,
            watch: Some(p.tau0.signum() * p.watch),
            phi_step: mc.phi_step_deg.to_radians(),
            threshold: self.threshold,
            target: self
                .target()
                .zip(p.reach.as_ref())
                .map(|(point, s)| TargetWatch {
                    point,
                    arrival: s.time,
                }),
        })
    }
}

/// The size and mode of a Monte-Carlo study.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(default, deny_unknown_fields))]
pub struct MonteCarloSpec {
    /// Number of runs.
    pub runs: usize,
    /// Closed loop (the radial PID) or open loop (constant torque).
    pub closed: bool,
    /// Step of the bands, deg of swept polar angle.
    pub phi_step_deg: f64,
}

impl Default for MonteCarloSpec {
    fn default() -> Self {
        Self {
            runs: DEFAULT_RUNS,
            closed: true,
            phi_step_deg: DEFAULT_PHI_STEP_DEG,
        }
    }
}

impl MonteCarloSpec {
    /// The paper's uncertainty (Sec. VI), the default of Monte-Carlo studies.
    pub fn uncertainty() -> Uncertainty {
        Uncertainty::paper()
    }

    /// Check the fields, naming the bad one.
    pub fn validate(&self) -> Result<()> {
        if self.runs == 0 {
            invalid("runs", 0.0, "must be at least 1")?;
        }
        if !(self.phi_step_deg > 0.0 && self.phi_step_deg.to_radians() < 1.0) {
            invalid(
                "phi_step_deg",
                self.phi_step_deg,
                "must lie in (0, 57.2958) deg (below 1 rad)",
            )?;
        }
        // The bands: every run's profile and the mean and spread, per step.
        // Blamed on the step when one run's bands alone are large.
        let steps = (360.0 / self.phi_step_deg).floor() + 1.0;
        let bytes = super::montecarlo::band_bytes(steps, self.runs);
        if super::montecarlo::band_bytes(steps, 1) > crate::resources::MEMORY_LIMIT / 8.0 {
            crate::resources::within_limit("phi_step_deg", self.phi_step_deg, bytes)?;
        }
        crate::resources::within_limit("runs", self.runs as f64, bytes)?;
        Ok(())
    }
}

/// A control job resolved on a chain and start.
#[derive(Debug, Clone, PartialEq)]
pub struct Prepared {
    /// The feed-forward torque, N m.
    pub tau0: f64,
    /// The reach solver's solution, for a target.
    pub reach: Option<Solution>,
    /// The desired torque, N m.
    pub desired: f64,
    /// The watched angle, rad swept (unsigned).
    pub watch: f64,
}

/// No torque of the range reaches the target.
#[derive(Debug, Clone, PartialEq)]
pub struct Unreachable {
    /// Why, in words.
    pub reason: String,
    /// The nearest point found.
    pub nearest: Option<Nearest>,
}

/// The nominal path of `torque` (N m) traced as every desired path is: at
/// [`DESIRED_SPACING`] with the loop's solver, to the end of the first cycle
/// (capped at the loop's duration).
pub fn desired_path(
    chain: &Chain,
    start: &State,
    torque: f64,
    lo: &LoopOptions,
) -> Result<CyclePath> {
    let opts = TraceOptions {
        solver: lo.solver,
        max_duration: lo.duration,
        max_spacing: DESIRED_SPACING,
        ..TraceOptions::default()
    };
    trace(chain, start, torque, &opts)
}

//! What `control` and `montecarlo` share: the feed-forward torque (a constant
//! or the reach solver's for a target), the radial PID, the sampled-data loop
//! and the uncertainty, as flags; checked with the flag names before any work.

use crate::args::{list, num, parse_list, List};
use crate::common::{self, Setup};
use crate::exit::{Infeasible, UsageError};
use anyhow::Result;
use clap::{Args, ValueEnum};
use hfm_core::control::noise::Uncertainty;
use hfm_core::control::pid::{CONVERGENCE_WINDOW_END, DEFAULT_ENGAGE_ANGLE, DEFAULT_HOLD_ANGLE};
use hfm_core::control::spec::{ControlSpec, FeedForward, Prepared, DEFAULT_REACH_RANGE};
use hfm_core::control::{Actuation, Gains, LoopOptions, DEFAULT_THRESHOLD, DEFAULT_WATCH_DEG};
use serde::Serialize;

/// Default pulse width of `--actuation impulse`, s.
pub const DEFAULT_PULSE_WIDTH: f64 = 1e-3;

/// Help of the gain flags.
const GAINS_NOTE: &str = "hfm's defaults (the core's Gains::DEFAULT) give the same median \
    error as the paper's Kp = 1, Ki = 0.1 read in SI units (--gains paper) with a smaller \
    90th percentile";

/// A named set of gains.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum GainsPreset {
    /// Kp = 1 N m/m, Ki = 0.1 N m/(m s), Kd = 0 (the paper's, in SI units)
    Paper,
}

/// How the command reaches the motor, as `--actuation` spells it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum ActuationArg {
    /// The command is held for the whole tick (zero-order hold)
    Continuous,
    /// The paper's torque impulses: the correction is applied as a pulse of
    /// --pulse-width at the start of each tick, scaled to the same angular
    /// impulse
    Impulse,
}

/// The controller and the loop.
#[derive(Debug, Clone, Args)]
pub struct ControllerArgs {
    #[arg(long, value_name = "T", allow_negative_numbers = true, conflicts_with = "target",
          help_heading = "Feed-forward",
          help = format!("Feed-forward (open-loop) torque, N m (positive: counter-clockwise) \
                          [default: {}]", num(crate::args::dflt().torque)))]
    pub torque: Option<f64>,

    #[arg(long, value_name = "X,Y", value_parser = parse_list, allow_hyphen_values = true,
          help_heading = "Feed-forward",
          help = format!("Aim at this point, m: the feed-forward torque is the one `hfm reach` \
                          finds (torques {},{} N m, earliest arrival); the error and the miss \
                          distance are reported there", num(DEFAULT_REACH_RANGE.0),
                          num(DEFAULT_REACH_RANGE.1)))]
    pub target: Option<List>,

    /// Torque whose nominal first-cycle path is the desired path, N m, of
    /// the sign of the feed-forward torque [default: the feed-forward torque]
    #[arg(
        long,
        value_name = "T",
        allow_negative_numbers = true,
        help_heading = "Feed-forward"
    )]
    pub desired_torque: Option<f64>,

    /// Named gains; --kp/--ki/--kd override them [default: hfm's, see --kp]
    #[arg(long, value_enum, value_name = "PRESET", help_heading = "PID")]
    pub gains: Option<GainsPreset>,

    #[arg(long, value_name = "KP", allow_negative_numbers = true, help_heading = "PID",
          help = format!("Proportional gain, N m/m [default: {}; {GAINS_NOTE}]",
                         num(Gains::default().kp)))]
    pub kp: Option<f64>,

    #[arg(long, value_name = "KI", allow_negative_numbers = true, help_heading = "PID",
          help = format!("Integral gain, N m/(m s) [default: {}]", num(Gains::default().ki)))]
    pub ki: Option<f64>,

    #[arg(long, value_name = "KD", allow_negative_numbers = true, help_heading = "PID",
          help = format!("Derivative gain, N m s/m [default: {}]", num(Gains::default().kd)))]
    pub kd: Option<f64>,

    #[arg(long, value_name = "DEG", allow_negative_numbers = true, help_heading = "PID",
          help = format!("The PID engages once the TCP has swept this polar angle, DEGREES \
                          [default: {}]", num(DEFAULT_ENGAGE_ANGLE.to_degrees().round())))]
    pub engage_deg: Option<f64>,

    #[arg(long, value_name = "DEG", allow_negative_numbers = true, help_heading = "PID",
          help = format!("Past this swept polar angle, DEGREES, the PID holds its last command \
                          (past a quarter turn the radius hardly depends on the torque) \
                          [default: {}]", num(DEFAULT_HOLD_ANGLE.to_degrees().round())))]
    pub hold_deg: Option<f64>,

    #[arg(long, value_name = "M", allow_negative_numbers = true, help_heading = "PID",
          help = format!("Converged once |r - r_desired| stays below this up to {} deg swept, m \
                          [default: {}]", num(CONVERGENCE_WINDOW_END.to_degrees().round()),
                          num(DEFAULT_THRESHOLD)))]
    pub threshold: Option<f64>,

    #[arg(long, value_name = "HZ", allow_negative_numbers = true, help_heading = "Loop",
          help = format!("Control rate, Hz [default: {}]", num(LoopOptions::default().rate)))]
    pub rate: Option<f64>,

    #[arg(long, value_name = "N", allow_negative_numbers = true, help_heading = "Loop",
          help = format!("Measurement delay, whole control ticks [default: {}]",
                         LoopOptions::default().delay_ticks))]
    pub delay_ticks: Option<usize>,

    /// How the command reaches the motor [default: continuous]
    #[arg(long, value_enum, value_name = "HOW", help_heading = "Loop")]
    pub actuation: Option<ActuationArg>,

    #[arg(long, value_name = "S", allow_negative_numbers = true, help_heading = "Loop",
          help = format!("Pulse width of --actuation impulse, s, at most 1/rate [default: {}]",
                         num(DEFAULT_PULSE_WIDTH)))]
    pub pulse_width: Option<f64>,

    #[arg(long, value_name = "T", allow_negative_numbers = true, help_heading = "Loop",
          help = format!("Torque limit of the motor, N m [default: {}]",
                         num(LoopOptions::default().tau_max)))]
    pub tau_max: Option<f64>,

    #[arg(long, value_name = "DEG", allow_negative_numbers = true, conflicts_with = "target",
          help_heading = "Loop",
          help = format!("Swept polar angle, DEGREES, where the radial error is reported when \
                          there is no --target [default: {}]", num(DEFAULT_WATCH_DEG)))]
    pub watch_deg: Option<f64>,

    /// Run the loop for this long, s, instead of to the end of the first
    /// cycle
    #[arg(
        long,
        value_name = "S",
        allow_negative_numbers = true,
        conflicts_with = "max_duration",
        help_heading = "Loop"
    )]
    pub duration: Option<f64>,

    #[arg(long, value_name = "S", allow_negative_numbers = true, help_heading = "Loop",
          help = format!("Give up a first cycle after this simulated time, s [default: {}, or \
                          the scenario file's [run] max_duration]",
                         num(LoopOptions::default().duration)))]
    pub max_duration: Option<f64>,

    /// Seed of the parameter error and the noise [default: 0]
    #[arg(
        long,
        value_name = "N",
        allow_negative_numbers = true,
        help_heading = "Uncertainty"
    )]
    pub seed: Option<u64>,
}

/// The uncertainty flags, with per-subcommand defaults (an `Uncertainty`:
/// the core's spec default of the job).
macro_rules! uncertainty_args {
    ($(#[$meta:meta])* $name:ident, $dflt:expr) => {
        $(#[$meta])*
        #[derive(Debug, Clone, clap::Args)]
        pub struct $name {
            #[arg(long, value_name = "E", allow_negative_numbers = true,
                  help_heading = "Uncertainty",
                  help = format!("Relative error of each mass and each joint damping of the \
                                  plant, drawn uniformly in +-E (0.05: +-5 %) [default: {}]",
                                 crate::args::num(($dflt).param_error)))]
            pub param_error: Option<f64>,

            #[arg(long, value_name = "X", allow_negative_numbers = true,
                  help_heading = "Uncertainty",
                  help = format!("Relative Gaussian noise (standard deviation) on the applied \
                                  torque and on each measured TCP coordinate: sets \
                                  --torque-noise and --measurement-noise [default: {}]",
                                 crate::args::num(($dflt).torque_noise)))]
            pub noise: Option<f64>,

            /// Relative Gaussian noise on the applied torque, drawn each tick
            /// [default: --noise]
            #[arg(long, value_name = "X", allow_negative_numbers = true,
                  help_heading = "Uncertainty")]
            pub torque_noise: Option<f64>,

            /// Relative Gaussian noise on each measured TCP coordinate
            /// [default: --noise]
            #[arg(long, value_name = "X", allow_negative_numbers = true,
                  help_heading = "Uncertainty")]
            pub measurement_noise: Option<f64>,

            /// Absolute Gaussian noise on each measured TCP coordinate, m
            /// (motion capture) [default: 0]
            #[arg(long, value_name = "M", allow_negative_numbers = true,
                  help_heading = "Uncertainty")]
            pub mocap_noise: Option<f64>,
        }

        impl $name {
            /// The uncertainty, checked.
            pub fn resolve(&self) -> anyhow::Result<Uncertainty> {
                crate::controller::uncertainty(
                    self.param_error.unwrap_or(($dflt).param_error),
                    self.noise.unwrap_or(($dflt).torque_noise),
                    self.torque_noise,
                    self.measurement_noise,
                    self.mocap_noise.unwrap_or(($dflt).measurement_noise_abs),
                )
            }
        }
    };
}
pub(crate) use uncertainty_args;

/// The uncertainty of the flags, checked with their names.
pub fn uncertainty(
    param_error: f64,
    noise: f64,
    torque_noise: Option<f64>,
    measurement_noise: Option<f64>,
    mocap_noise: f64,
) -> Result<Uncertainty> {
    let u = Uncertainty {
        param_error,
        torque_noise: torque_noise.unwrap_or(noise),
        measurement_noise: measurement_noise.unwrap_or(noise),
        measurement_noise_abs: mocap_noise,
    };
    for (flag, v, unit) in [
        ("--param-error", param_error, "relative"),
        ("--noise", noise, "relative"),
        ("--torque-noise", u.torque_noise, "relative"),
        ("--measurement-noise", u.measurement_noise, "relative"),
        ("--mocap-noise", mocap_noise, "m"),
    ] {
        if !(v.is_finite() && v >= 0.0) {
            return Err(UsageError(format!(
                "{flag} {v}: must be non-negative and finite ({unit})"
            ))
            .into());
        }
    }
    if param_error >= 1.0 {
        return Err(UsageError(format!(
            "--param-error {param_error}: must be below 1 (a relative error; 0.05 is +-5 %)"
        ))
        .into());
    }
    Ok(u)
}

/// Where the feed-forward torque came from.
#[derive(Debug, Clone, Serialize)]
pub struct FeedForwardJson {
    /// N m.
    pub torque: f64,
    /// `"torque"` (the flag or its default) or `"reach"` (the target's).
    pub source: &'static str,
    /// The reach solution, for a target.
    pub reach: Option<ReachJson>,
}

/// The reach solver's answer for a target.
#[derive(Debug, Clone, Serialize)]
pub struct ReachJson {
    /// Torque range searched, N m.
    pub torque_range: [f64; 2],
    /// Time of arrival, s.
    pub time: f64,
    /// Swept polar angle at arrival, deg (signed like the torque).
    pub phi_deg: f64,
    /// Radial miss of the nominal path at the target's polar angle, m.
    pub radial_miss: f64,
}

/// The PID as configured, for the JSON.
#[derive(Debug, Clone, Serialize)]
pub struct PidJson {
    /// Preset named by --gains, if any.
    pub preset: Option<&'static str>,
    /// N m/m.
    pub kp: f64,
    /// N m/(m s).
    pub ki: f64,
    /// N m s/m.
    pub kd: f64,
    /// deg.
    pub engage_deg: f64,
    /// deg.
    pub hold_deg: f64,
    /// m.
    pub threshold: f64,
}

/// The loop as configured, for the JSON.
#[derive(Debug, Clone, Serialize)]
pub struct LoopJson {
    /// Hz.
    pub rate: f64,
    /// Ticks.
    pub delay_ticks: usize,
    /// `"continuous"` or `"impulse"`.
    pub actuation: &'static str,
    /// s (null: continuous).
    pub pulse_width: Option<f64>,
    /// N m.
    pub tau_max: f64,
    /// s; null: to the end of the first cycle.
    pub duration: Option<f64>,
    /// Cap of the first cycle, s.
    pub max_duration: Option<f64>,
}

/// The uncertainty, for the JSON.
#[derive(Debug, Clone, Serialize)]
pub struct UncertaintyJson {
    /// Relative, uniform +-.
    pub param_error: f64,
    /// Relative, Gaussian.
    pub torque_noise: f64,
    /// Relative, Gaussian, per coordinate.
    pub measurement_noise: f64,
    /// m, Gaussian, per coordinate.
    pub mocap_noise: f64,
    /// Seed.
    pub seed: u64,
}

/// The watched angle, for the JSON.
#[derive(Debug, Clone, Serialize)]
pub struct WatchJson {
    /// Swept polar angle, deg (in the direction of motion).
    pub angle_deg: f64,
    /// `"target"` or `"--watch-deg"`.
    pub from: &'static str,
    /// The target, m.
    pub target: Option<[f64; 2]>,
}

/// The flags, checked and resolved (before any heavy work).
#[derive(Debug, Clone)]
pub struct Settings {
    /// The target, m.
    pub target: Option<[f64; 2]>,
    /// The constant torque of `--torque` (or the default); `None` with a target.
    pub torque: Option<f64>,
    /// `--desired-torque`.
    pub desired_torque: Option<f64>,
    /// Gains.
    pub gains: Gains,
    /// Preset name.
    pub preset: Option<&'static str>,
    /// rad.
    pub engage: f64,
    /// rad.
    pub hold: f64,
    /// m.
    pub threshold: f64,
    /// Swept angle, rad (unsigned), when there is no target.
    pub watch_angle: f64,
    /// The loop.
    pub loop_options: LoopOptions,
    /// Seed.
    pub seed: u64,
}

impl Settings {
    /// The JSON of the PID.
    pub fn pid_json(&self) -> PidJson {
        PidJson {
            preset: self.preset,
            kp: self.gains.kp,
            ki: self.gains.ki,
            kd: self.gains.kd,
            engage_deg: self.engage.to_degrees(),
            hold_deg: self.hold.to_degrees(),
            threshold: self.threshold,
        }
    }

    /// The JSON of the loop.
    pub fn loop_json(&self) -> LoopJson {
        let o = &self.loop_options;
        let (actuation, pulse_width) = match o.actuation {
            Actuation::Continuous => ("continuous", None),
            Actuation::Impulse { width } => ("impulse", Some(width)),
        };
        LoopJson {
            rate: o.rate,
            delay_ticks: o.delay_ticks,
            actuation,
            pulse_width,
            tau_max: o.tau_max,
            duration: (!o.until_first_cycle).then_some(o.duration),
            max_duration: o.until_first_cycle.then_some(o.duration),
        }
    }
}

/// The JSON of an uncertainty.
pub fn uncertainty_json(u: &Uncertainty, seed: u64) -> UncertaintyJson {
    UncertaintyJson {
        param_error: u.param_error,
        torque_noise: u.torque_noise,
        measurement_noise: u.measurement_noise,
        mocap_noise: u.measurement_noise_abs,
        seed,
    }
}

fn finite(v: f64, flag: &str, unit: &str) -> Result<f64> {
    if v.is_finite() {
        Ok(v)
    } else {
        Err(UsageError(format!("{flag} {v}: must be finite ({unit})")).into())
    }
}

fn non_negative(v: f64, flag: &str, unit: &str) -> Result<f64> {
    if v.is_finite() && v >= 0.0 {
        Ok(v)
    } else {
        Err(UsageError(format!(
            "{flag} {v}: must be non-negative and finite ({unit})"
        ))
        .into())
    }
}

/// Check the flags with their names.
pub fn settings(a: &ControllerArgs, setup: &Setup) -> Result<Settings> {
    let target = match &a.target {
        Some(t) => {
            let (x, y) = common::pair(t, "--target", "X,Y")?;
            if !(x.is_finite() && y.is_finite()) {
                return Err(UsageError(format!(
                    "--target {}: the coordinates must be finite (m)",
                    list(&t.0)
                ))
                .into());
            }
            Some([x, y])
        }
        None => None,
    };
    let torque = match (target, a.torque) {
        (Some(_), _) => None,
        (None, t) => Some(t.unwrap_or(crate::args::dflt().torque)),
    };
    if let Some(t) = torque {
        if !(t.is_finite() && t != 0.0) {
            return Err(UsageError(format!(
                "--torque {t}: must be non-zero and finite (N m; its sign gives the direction)"
            ))
            .into());
        }
    }
    if let Some(d) = a.desired_torque {
        if !(d.is_finite() && d != 0.0) {
            return Err(UsageError(format!(
                "--desired-torque {d}: must be non-zero and finite (N m)"
            ))
            .into());
        }
        if let Some(t) = torque {
            if d.signum() != t.signum() {
                return Err(UsageError(format!(
                    "--desired-torque {d}: must have the sign of the feed-forward torque {} N m",
                    num(t)
                ))
                .into());
            }
        }
    }
    let base = match a.gains {
        Some(GainsPreset::Paper) => Gains::PAPER,
        None => Gains::default(),
    };
    let gains = Gains {
        kp: non_negative(a.kp.unwrap_or(base.kp), "--kp", "N m/m")?,
        ki: non_negative(a.ki.unwrap_or(base.ki), "--ki", "N m/(m s)")?,
        kd: non_negative(a.kd.unwrap_or(base.kd), "--kd", "N m s/m")?,
    };
    let engage = a.engage_deg.map_or(Ok(DEFAULT_ENGAGE_ANGLE), |d| {
        non_negative(d, "--engage-deg", "deg").map(f64::to_radians)
    })?;
    let hold = a.hold_deg.map_or(Ok(DEFAULT_HOLD_ANGLE), |d| {
        finite(d, "--hold-deg", "deg").map(f64::to_radians)
    })?;
    if hold <= engage || hold > std::f64::consts::TAU {
        return Err(UsageError(format!(
            "--hold-deg {}: must lie above the engage angle {} deg and at most 360 deg",
            common::short(hold.to_degrees()),
            common::short(engage.to_degrees())
        ))
        .into());
    }
    let threshold = common::positive(a.threshold.unwrap_or(DEFAULT_THRESHOLD), "--threshold", "m")?;
    let watch_deg = a.watch_deg.unwrap_or(DEFAULT_WATCH_DEG);
    if !(watch_deg.is_finite() && watch_deg > 0.0 && watch_deg <= 360.0) {
        return Err(
            UsageError(format!("--watch-deg {watch_deg}: must lie in (0, 360] deg")).into(),
        );
    }
    let defaults = LoopOptions::default();
    let rate = common::positive(a.rate.unwrap_or(defaults.rate), "--rate", "Hz")?;
    let actuation = match a.actuation.unwrap_or(ActuationArg::Continuous) {
        ActuationArg::Continuous => {
            if let Some(w) = a.pulse_width {
                return Err(UsageError(format!(
                    "--pulse-width {w}: only with --actuation impulse"
                ))
                .into());
            }
            Actuation::Continuous
        }
        ActuationArg::Impulse => {
            let width = a.pulse_width.unwrap_or(DEFAULT_PULSE_WIDTH);
            if !(width > 0.0 && width <= 1.0 / rate) {
                return Err(UsageError(format!(
                    "--pulse-width {width}: must lie in (0, 1/rate] = (0, {}] s at --rate {}",
                    num(1.0 / rate),
                    num(rate)
                ))
                .into());
            }
            Actuation::Impulse { width }
        }
    };
    let tau_max = common::positive(a.tau_max.unwrap_or(defaults.tau_max), "--tau-max", "N m")?;
    for (flag, t) in [("--torque", torque), ("--desired-torque", a.desired_torque)] {
        if let Some(t) = t.filter(|t| t.abs() > tau_max) {
            return Err(UsageError(format!(
                "{flag} {t}: exceeds --tau-max {} N m",
                num(tau_max)
            ))
            .into());
        }
    }
    let (until_first_cycle, duration) = match a.duration {
        Some(d) => (false, common::positive(d, "--duration", "s")?),
        None => match (a.max_duration, setup.file_max_duration) {
            (Some(v), _) => (true, common::positive(v, "--max-duration", "s")?),
            (None, Some(v)) => (
                true,
                common::positive(v, "[run] max_duration of the scenario file", "s")?,
            ),
            (None, None) => (true, defaults.duration),
        },
    };
    Ok(Settings {
        target,
        torque,
        desired_torque: a.desired_torque,
        gains,
        preset: a.gains.map(|_| "paper"),
        engage,
        hold,
        threshold,
        watch_angle: watch_deg.to_radians(),
        loop_options: LoopOptions {
            rate,
            delay_ticks: a.delay_ticks.unwrap_or(defaults.delay_ticks),
            actuation,
            tau_max,
            until_first_cycle,
            duration,
            solver: setup.scenario.solver,
            path_spacing: None,
        },
        seed: a.seed.unwrap_or(0),
    })
}

impl Settings {
    /// The core's spec of these settings under the uncertainty `u`, with the
    /// reach solver capped at the analyses' first-cycle cap.
    pub fn spec(&self, u: Uncertainty, setup: &Setup) -> Result<ControlSpec> {
        Ok(ControlSpec {
            feed_forward: match (self.target, self.torque) {
                (Some(t), _) => FeedForward::Target(t),
                (None, t) => FeedForward::Torque(t.expect("a torque without a target")),
            },
            desired_torque: self.desired_torque,
            gains: self.gains,
            engage_angle: self.engage,
            hold_angle: self.hold,
            threshold: self.threshold,
            watch_angle: self.watch_angle,
            loop_options: self.loop_options,
            uncertainty: u,
            seed: self.seed,
            reach_range: DEFAULT_REACH_RANGE,
            reach_max_duration: common::max_duration(setup, None)?,
        })
    }
}

/// Resolve the spec on the setup's chain and start ([`ControlSpec::prepare`]):
/// the feed-forward torque of `--torque` or of the reach solver for the
/// target (the same as `hfm reach --target X,Y` with the same chain, start
/// and solver: range -0.3..0.3 N m, earliest arrival), the desired torque and
/// the watched angle. Unreachable: exit 3.
pub fn prepare(spec: &ControlSpec, setup: &Setup) -> Result<(FeedForwardJson, Prepared)> {
    let pb = spec.target().map(|t| {
        common::spinner(&format!(
            "searching the torque for ({}, {}) m",
            num(t[0]),
            num(t[1])
        ))
    });
    let result = spec.prepare(&setup.chain, &setup.start);
    if let Some(pb) = pb {
        pb.finish_and_clear();
    }
    let prepared = match result.map_err(common::option_error)? {
        Ok(p) => p,
        Err(u) => {
            let t = spec.target().expect("only a target can be unreachable");
            return Err(Infeasible(common::unreachable_message(
                t,
                &u.reason,
                u.nearest.as_ref(),
            ))
            .into());
        }
    };
    let ff = FeedForwardJson {
        torque: prepared.tau0,
        source: if prepared.reach.is_some() {
            "reach"
        } else {
            "torque"
        },
        reach: prepared.reach.as_ref().map(|best| ReachJson {
            torque_range: [spec.reach_range.0, spec.reach_range.1],
            time: best.time,
            phi_deg: best.phi.to_degrees(),
            radial_miss: best.distance,
        }),
    };
    Ok((ff, prepared))
}

/// The watched angle as JSON.
pub fn watch_json(s: &Settings, angle: f64) -> WatchJson {
    WatchJson {
        angle_deg: angle.to_degrees(),
        from: if s.target.is_some() {
            "target"
        } else {
            "--watch-deg"
        },
        target: s.target,
    }
}

//! The flags that `control`, `montecarlo` and the rig share: the
//! feed-forward torque (a constant or the reach solver's for a target), the
//! radial PID, the sampled-data loop and the uncertainty. Every default the
//! help states is the core's; [`spec`] maps the flags to the core's
//! [`hfm_core::control::spec::ControlSpec`], which checks them.

pub mod spec;

use crate::args::{num, parse_list, List};
use clap::{Args, ValueEnum};
use hfm_core::control::pid::{CONVERGENCE_WINDOW_END, DEFAULT_ENGAGE_ANGLE, DEFAULT_HOLD_ANGLE};
use hfm_core::control::spec::{DEFAULT_REACH_RANGE, DEFAULT_TORQUE};
use hfm_core::control::{
    Gains, LoopOptions, DEFAULT_PULSE_WIDTH, DEFAULT_THRESHOLD, DEFAULT_WATCH_DEG,
};

pub use spec::{map, unreachable, Mapped};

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
                          [default: {}]", num(DEFAULT_TORQUE)))]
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
            /// The flags as given.
            fn given(&self) -> $crate::control_args::spec::UncertaintyFlags {
                $crate::control_args::spec::UncertaintyFlags {
                    param_error: self.param_error,
                    noise: self.noise,
                    torque_noise: self.torque_noise,
                    measurement_noise: self.measurement_noise,
                    mocap_noise: self.mocap_noise,
                }
            }

            /// Set the spec's uncertainty: the job's default, then the flags.
            #[allow(dead_code)]
            pub fn apply(&self, m: &mut $crate::control_args::Mapped) {
                m.spec.uncertainty = self.given().apply($dflt, &mut m.names);
            }

            /// The uncertainty alone, checked with the flag names.
            #[allow(dead_code)]
            pub fn resolve(&self) -> anyhow::Result<hfm_core::control::noise::Uncertainty> {
                let mut names = Vec::new();
                let u = self.given().apply($dflt, &mut names);
                u.validate()
                    .map_err(|e| $crate::common::spec_error(e, &names))?;
                Ok(u)
            }
        }
    };
}
pub(crate) use uncertainty_args;

//! The flags of what `hfm identify` fits (the damping, a damping rate, a
//! mass scale, the springs, the mocap frame, the onsets) and of how (the
//! expected noise, the iterations, the delay, bounds, loss and intervals).

use crate::args::{num, parse_list, List};
use clap::{Args, ValueEnum};
use hfm_core::identify::{FitSpec, DEFAULT_EXPECTED_NOISE, FAIL_RATIO};

/// What to fit of the damping, as `--fit` spells it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum FitArg {
    /// One common factor on the damping of every joint (one value when the
    /// start values are equal)
    Damping,
    /// One damping per joint
    DampingPerJoint,
}

/// The loss of the residuals, as `--loss` spells it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum LossArg {
    /// Least squares
    Squares,
    /// Huber's loss: residuals beyond --huber-threshold robust standard
    /// deviations count linearly (outliers such as marker swaps are set
    /// aside and listed)
    Huber,
}

/// `--bounds NAME=LO,HI`.
#[derive(Debug, Clone, PartialEq)]
pub struct BoundArg {
    pub name: String,
    pub lower: f64,
    pub upper: f64,
}

/// Parse `NAME=LO,HI` (numbers may be -inf, inf), naming the bad part.
pub fn parse_bound(s: &str) -> std::result::Result<BoundArg, String> {
    let Some((name, range)) = s.split_once('=') else {
        return Err(format!("'{s}' is not NAME=LO,HI (e.g. damping=1e-5,1e-3)"));
    };
    let name = name.trim();
    if name.is_empty() {
        return Err(format!("'{s}': the parameter's name is empty"));
    }
    match parse_list(range)?.0.as_slice() {
        &[lower, upper] if !(lower.is_nan() || upper.is_nan()) => {
            if lower > upper {
                return Err(format!("'{s}': the lower bound is above the upper"));
            }
            Ok(BoundArg {
                name: name.to_string(),
                lower,
                upper,
            })
        }
        _ => Err(format!("'{s}': give two numbers LO,HI after the name")),
    }
}

/// What is fitted: the damping and the optional parameters, the mocap frame
/// and the onsets; the expected noise and the iterations.
#[derive(Debug, Clone, Args)]
pub struct FittedArgs {
    /// What to fit of the damping [default: damping]
    #[arg(long, value_enum, value_name = "WHAT", help_heading = "Fit")]
    pub fit: Option<FitArg>,

    /// Also fit a common velocity-dependent damping b1 (b = b0 + b1 |dq|,
    /// N m s^2/rad^2)
    #[arg(long, help_heading = "Fit")]
    pub fit_damping_rate: bool,

    /// Also fit a common scale of the link masses
    #[arg(long, help_heading = "Fit")]
    pub fit_mass_scale: bool,

    /// Also fit the joint springs' stiffness (N m/rad; a common scale on
    /// --stiffness, the start values, e.g. a rope's bending stiffness)
    #[arg(long, help_heading = "Fit")]
    pub fit_stiffness: bool,

    /// Fix the mocap frame instead of fitting it: rotation in DEGREES
    /// (counter-clockwise, model to mocap), origin of the model (the motor
    /// axis) in the mocap frame, m
    #[arg(long, value_name = "PSI_DEG,OX,OY", value_parser = parse_list,
          allow_hyphen_values = true, help_heading = "Fit")]
    pub fix_frame: Option<List>,

    /// Do not fit the onsets: the torque switches on at each recording's
    /// first sample
    #[arg(long, help_heading = "Fit")]
    pub fix_onset: bool,

    #[arg(long, value_name = "M", allow_negative_numbers = true, help_heading = "Fit",
          help = format!("Expected marker noise per axis, m: the fit warns when the residual \
                          RMS exceeds 3 times it and fails (exit 3) above {} times it without \
                          convergence [default: {}]", num(FAIL_RATIO), num(DEFAULT_EXPECTED_NOISE)))]
    pub expected_noise: Option<f64>,

    #[arg(long, value_name = "N", help_heading = "Fit",
          help = format!("Largest number of Levenberg-Marquardt iterations [default: {}]",
                         FitSpec::default().max_iterations))]
    pub max_iterations: Option<usize>,
}

/// How the fit runs: the delay, the bounds, the loss and the intervals.
#[derive(Debug, Clone, Args)]
pub struct EstimatorArgs {
    /// Delay from the torque's clock to the recordings', s: a command acts
    /// this much later (given; the start value with --fit-delay) [default: 0]
    #[arg(
        long,
        value_name = "S",
        allow_negative_numbers = true,
        help_heading = "Fit"
    )]
    pub delay: Option<f64>,

    /// Fit the delay (one for all recordings): with recorded torques
    /// (--torque-column, rig records) or with --fix-onset
    #[arg(long, help_heading = "Fit")]
    pub fit_delay: bool,

    /// Bound a fitted parameter, NAME=LO,HI in the unit its estimate is
    /// reported in (SI; frame_rotation_deg in deg): -inf or inf for an open
    /// side, LO = HI fixes it; repeat the flag for several parameters
    #[arg(long = "bounds", value_name = "NAME=LO,HI", value_parser = parse_bound,
          allow_hyphen_values = true, help_heading = "Fit")]
    pub bounds: Vec<BoundArg>,

    /// The loss of the residuals [default: squares]
    #[arg(long, value_enum, value_name = "LOSS", help_heading = "Fit")]
    pub loss: Option<LossArg>,

    #[arg(long, value_name = "C", allow_negative_numbers = true, help_heading = "Fit",
          help = format!("Huber's threshold in robust standard deviations of the residuals \
                          (1.4826 times their median magnitude) [default: {}]",
                         num(FitSpec::default().huber_threshold)))]
    pub huber_threshold: Option<f64>,

    /// Also find the profile-likelihood interval of each damping parameter
    /// (the cost minimized over the others with the damping held; refits)
    #[arg(long, help_heading = "Fit")]
    pub profile: bool,

    #[arg(long, value_name = "LEVEL", allow_negative_numbers = true, help_heading = "Fit",
          help = format!("Level of the confidence intervals (Student's t on the linearized \
                          covariance), in (0, 1) [default: {}]",
                         num(FitSpec::default().confidence)))]
    pub confidence: Option<f64>,
}

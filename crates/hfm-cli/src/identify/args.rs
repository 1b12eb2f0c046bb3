//! The flags of `hfm identify`.

use crate::args::{num, parse_list, ChainArgs, List, SolverArgs};
use clap::{Args, ValueEnum};
use hfm_core::identify::{FitSpec, DEFAULT_EXPECTED_NOISE, FAIL_RATIO};
use hfm_io::{CsvOptions, OutputTarget};
use std::path::PathBuf;

pub use hfm_io::recording::observe::DEFAULT_MARKER;

/// What to fit of the damping, as `--fit` spells it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum FitArg {
    /// One common factor on the damping of every joint (one value when the
    /// start values are equal)
    Damping,
    /// One damping per joint
    DampingPerJoint,
}

/// How `--select-links` splits the chain, as `--split` spells it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum SplitArg {
    /// Equal links of the chain's length, mass, mass position, damping
    Equal,
    /// A rope of the chain's length and mass split into N
    Rope,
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

/// Length unit of CSV recordings, as `--units` spells it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum UnitsArg {
    /// Metres
    M,
    /// Millimetres
    Mm,
}

/// Fit the joint damping of the chain to motion-capture recordings of known
/// constant (or recorded) torques, with the mocap frame and each recording's
/// torque onset as nuisance parameters.
///
/// Model of a recording: the chain rests in its start configuration
/// (--theta0, default straight along -y) until the motor switches on at the
/// onset, then the known torque acts. A marker position in the mocap frame is
/// R(psi) p_model(t - onset) + (ox, oy). Only x and y of the marker are used:
/// the rig's plane must be the mocap x-y plane (z is ignored; a z spanning
/// more than 10 % of the reach gets a warning). Missing samples (empty or NaN
/// cells, occluded C3D points) are skipped. The fit is Levenberg-Marquardt;
/// standard errors and correlations come from the Jacobian at the optimum.
/// The chain flags give the start values of the fitted parameters and the
/// fixed ones (lengths, masses unless --fit-mass-scale, N). Units are SI (m,
/// s, N m, N m s/rad) except where a flag or a field says deg or mm.
#[derive(Debug, Clone, Args)]
#[command(
    after_help = "The mocap frame is fitted by default: its start value is \
    the best rotation on a 10 deg grid with the offset solved in closed form, or, with \
    --base-markers B1,B2,B3, built from the base plate of the first recording as the rig \
    builds it (docs/mocap.md): the mean positions of the three markers, origin = B1 (on \
    the motor axis), model +x from B1 towards B2, B3 off that line on its +y side. \
    --fix-frame fixes the frame instead. Onsets are fitted per \
    recording (start: shortly before the TCP first moves 1 mm); --fix-onset puts the \
    onset at each recording's first sample. With --torque-column the column gives the \
    onset (its switch-on), so the onsets are not fitted: the torque is held from sample \
    to sample from the first sample on.\n\
    Warnings (poor fit, systematic residuals, no convergence, a tilted plane) are printed \
    as `warning: ...` lines on stderr and listed in the JSON; the exit code stays 0. The \
    fit FAILS, exit 3 with the outputs left as they were, only when it did not converge \
    within --max-iterations AND its residual RMS exceeds 10 times --expected-noise.\n\
    --scenario-out writes the chain with the fitted damping and masses (plus the start, \
    the solver, the first recording's torque and its duration from the onset) as a \
    scenario file for `hfm simulate --scenario`; the frame, the onsets and a fitted \
    damping rate are not part of a scenario and are noted in its comments. --overlay \
    writes recording (index), t (s), x_measured, y_measured, x_fitted, y_fitted (m, mocap \
    frame), residual (m, distance measured-fitted; empty where the marker is missing).\n\
    The scenario file gives the chain (the start values), the start and the solver; its \
    [input] and [run] keys are not used.\n\
    Examples: hfm identify examples/recordings/rig_tau0.05.csv \
    examples/recordings/rig_tau0.08.csv --torque 0.05,0.08; hfm identify run.c3d --torque \
    0.05 --marker TCP --base-markers BASE1,BASE2,BASE3 --json --scenario-out fitted.toml.\n\
    Exit codes: 0 ok (also with warnings), 1 run-time failure, 2 bad input, 3 the fit \
    failed."
)]
pub struct IdentifyArgs {
    /// Recording files: C3D if the extension is .c3d, else CSV (a header row,
    /// then one row per frame; `#` lines are skipped), or rig records of
    /// `hfm rig run --record` (every frame and command with its times)
    #[arg(value_name = "REC", required = true)]
    pub recordings: Vec<PathBuf>,

    #[command(flatten)]
    pub chain: ChainArgs,

    /// Known constant motor torque of each recording, N m (positive:
    /// counter-clockwise): one value for all or one per recording, in order.
    /// Not for rig records (`hfm rig run --record`), which carry their
    /// commands
    #[arg(long, value_name = "T[,T..]", value_parser = parse_list, allow_hyphen_values = true,
          conflicts_with = "torque_column", help_heading = "Torque")]
    pub torque: Option<List>,

    /// Take each recording's torque (N m, held from sample to sample) from
    /// this column of its CSV file instead; the onsets are then not fitted
    #[arg(long, value_name = "NAME", help_heading = "Torque")]
    pub torque_column: Option<String>,

    #[arg(long, value_name = "NAME", help_heading = "Recordings",
          help = format!("Time column of CSV recordings (s) [default: {}]",
                         CsvOptions::default().time))]
    pub time_column: Option<String>,

    #[arg(
        long,
        value_name = "HZ",
        allow_negative_numbers = true,
        help_heading = "Recordings",
        help = "Frame rate of CSV recordings, Hz: required without a time column, checked \
                  against it otherwise"
    )]
    pub rate: Option<f64>,

    #[arg(long, value_name = "NAME", help_heading = "Recordings",
          help = format!("Marker x column of CSV recordings [default: {}]",
                         CsvOptions::default().x))]
    pub x_column: Option<String>,

    #[arg(long, value_name = "NAME", help_heading = "Recordings",
          help = format!("Marker y column of CSV recordings [default: {}]",
                         CsvOptions::default().y))]
    pub y_column: Option<String>,

    /// Length unit of CSV recordings (C3D files carry their own) [default: m]
    #[arg(long, value_enum, value_name = "UNIT", help_heading = "Recordings")]
    pub units: Option<UnitsArg>,

    #[arg(long, value_name = "LABEL", help_heading = "Recordings",
          help = format!("The chain's tip marker: a C3D point label (Vicon's Subject:LABEL \
                          matches too) or, in a multi-marker CSV, the LABEL of LABEL_x, LABEL_y \
                          columns; the --x-column/--y-column pair is labelled {DEFAULT_MARKER} \
                          [default: {DEFAULT_MARKER}]"))]
    pub marker: Option<String>,

    /// The three base-plate markers' labels in the order BASE1 (on the motor
    /// axis), BASE2 (on the model's +x axis), BASE3 (on its +y side), e.g.
    /// BASE1,BASE2,BASE3: they give the start value of the fitted frame
    #[arg(
        long,
        value_name = "B1,B2,B3",
        value_delimiter = ',',
        conflicts_with = "fix_frame",
        help_heading = "Recordings"
    )]
    pub base_markers: Option<Vec<String>>,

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

    /// Held-out recordings (repeat the flag): predicted by the fitted chain
    /// in the fitted frame, only their onsets fitted; their prediction
    /// error (RMS per axis, m) is reported
    #[arg(long, value_name = "FILE", help_heading = "Validation")]
    pub validate: Vec<PathBuf>,

    /// Known torque of each held-out recording, N m: one for all or one per
    /// --validate file (with --torque-column, the column is used)
    #[arg(long, value_name = "T[,T..]", value_parser = parse_list, allow_hyphen_values = true,
          help_heading = "Validation")]
    pub validate_torque: Option<List>,

    /// Leave-one-recording-out cross-validation: fit all recordings but
    /// one, predict that one, for each (needs two recordings or more)
    #[arg(long, help_heading = "Validation")]
    pub cross_validate: bool,

    /// Model selection: fit the recordings with chains of these numbers of
    /// equal links (the chain's total length and mass, its damping as the
    /// start value) and report each one's residual, AIC, BIC and (with two
    /// recordings or more) leave-one-out error; the smallest BIC is chosen
    #[arg(long, value_name = "N[,N..]", value_parser = parse_list, help_heading = "Validation")]
    pub select_links: Option<List>,

    /// How --select-links splits the chain: equal links (its mass position
    /// and mean damping) or a rope (masses at the links' middles, inner
    /// damping c N / L of the bending dissipation c read off the chain's
    /// inner joints, the base joint's own) [default: equal]
    #[arg(
        long,
        value_enum,
        value_name = "HOW",
        requires = "select_links",
        help_heading = "Validation"
    )]
    pub split: Option<SplitArg>,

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

    /// Write the fitted chain as a scenario file (TOML) for `hfm simulate
    /// --scenario`; `-` is stdout. Replaced only when the fit succeeds
    #[arg(long, value_name = "FILE.toml", help_heading = "Output")]
    pub scenario_out: Option<OutputTarget>,

    /// Write the fitted mocap frame as the rig's calibration file (TOML:
    /// rotation_deg, offset) for `hfm rig run --calibration`; `-` is stdout.
    /// Replaced only when the fit succeeds
    #[arg(long, value_name = "FILE.toml", help_heading = "Output")]
    pub calibration_out: Option<OutputTarget>,

    /// Write measured and fitted positions as CSV for an overlay plot; `-` is
    /// stdout. Replaced only when the fit succeeds
    #[arg(long, value_name = "FILE.csv", help_heading = "Output")]
    pub overlay: Option<OutputTarget>,

    /// Write a self-contained HTML report (index.html, the figures also as
    /// PNGs) into this directory (created if missing; its report files
    /// replaced). Written only when the fit succeeds
    #[arg(long, value_name = "DIR", help_heading = "Output")]
    pub report: Option<PathBuf>,

    /// Print the result as one JSON document on stdout (else a table on
    /// stderr)
    #[arg(long, help_heading = "Output")]
    pub json: bool,

    #[command(flatten)]
    pub solver: SolverArgs,
}

impl IdentifyArgs {
    /// How the recordings' CSV files are read: the flags over hfm-io's defaults.
    pub fn csv_options(&self) -> hfm_io::CsvOptions {
        let d = hfm_io::CsvOptions::default();
        hfm_io::CsvOptions {
            time: self.time_column.clone().unwrap_or(d.time),
            rate: self.rate,
            x: self.x_column.clone().unwrap_or(d.x),
            y: self.y_column.clone().unwrap_or(d.y),
            z: d.z,
            torque: self.torque_column.clone(),
            label: DEFAULT_MARKER.into(),
            units: match self.units {
                Some(UnitsArg::Mm) => hfm_io::Units::Millimetres,
                _ => hfm_io::Units::Metres,
            },
            ..d
        }
    }
}

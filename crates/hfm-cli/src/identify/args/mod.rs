//! The flags of `hfm identify`: the recordings, the chain and the outputs;
//! the other groups in submodules (how the recordings are read, what is
//! fitted and how, the validation).

use crate::args::{ChainArgs, SolverArgs};
use clap::Args;
use hfm_io::OutputTarget;
use std::path::PathBuf;

mod fit;
mod reading;
mod validation;

pub use fit::{BoundArg, EstimatorArgs, FitArg, FittedArgs, LossArg};
pub use reading::ReadingArgs;
pub use validation::{SplitArg, ValidationArgs};

pub use hfm_io::recording::observe::DEFAULT_MARKER;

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

    #[command(flatten)]
    pub reading: ReadingArgs,

    #[command(flatten)]
    pub fitted: FittedArgs,

    #[command(flatten)]
    pub validation: ValidationArgs,

    #[command(flatten)]
    pub estimator: EstimatorArgs,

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

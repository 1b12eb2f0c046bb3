//! The flags of `hfm montecarlo`: the number of runs, the loop, the bands,
//! the controller and the uncertainty, the outputs; and the check of the
//! PID's flags against the open loop.

use crate::args::{num, ChainArgs, SolverArgs};
use crate::control_args::{uncertainty_args, ControllerArgs};
use crate::exit::UsageError;
use crate::shard::ShardArgs;
use anyhow::Result;
use clap::{Args, ValueEnum};
use hfm_io::OutputTarget;

/// Default step of the bands, deg.
pub use hfm_core::control::spec::DEFAULT_PHI_STEP_DEG;
/// The paper's number of runs.
pub use hfm_core::control::spec::DEFAULT_RUNS;

uncertainty_args!(
    /// Parameter error and noise of `montecarlo` (the paper's Sec. VI by default).
    McUncertaintyArgs,
    hfm_core::control::spec::MonteCarloSpec::uncertainty()
);

/// The controller of every run, as `--mode` spells it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum ModeArg {
    /// The constant feed-forward torque
    Open,
    /// The radial PID on the desired path
    Closed,
}

/// Repeat a run with random parameter error and noise and report the spread
/// of the TCP (the paper's grey bands, Sec. VI: 50 runs, 5 % parameter error,
/// 2 % noise on the input and the measurement).
///
/// Run i draws its plant and its noise from (--seed, i) alone, so the result
/// does not depend on the number of threads (RAYON_NUM_THREADS). The spread
/// at a swept polar angle is sqrt(var x + var y) (sample variances over the
/// runs) of the TCP where each run first passes that angle on its main sweep.
/// Units are SI (m, s, N m, rad) except where a flag or a field says deg.
#[derive(Debug, Clone, Args)]
#[command(
    after_help = "The CSV (only with --output) has one row per angle that every run \
    reached: phi_deg (swept polar angle, deg, signed like the torque), mean_x, mean_y \
    (m, the mean TCP there), spread (m). The summary gives the largest and the mean \
    spread in m, cm and % of the chain's length (sum L_k) beside the paper's (0.93 cm = \
    6.11 %, 0.2978 cm); for the closed loop the distribution of the convergence \
    angles; with --target that of the miss distances (|TCP - target| where a run \
    passes the target's polar angle), and the approach: each run's nearest approach to \
    the target up to twice the nominal arrival time and its TCP at the nominal arrival, \
    with their spreads (this measure also holds among pegs, --obstacle, where paths may \
    stop, reverse or wrap). The scenario file gives the \
    chain, the start and the solver (and [run] max_duration); its [input] and other \
    [run] keys are not used.\n\
    Examples: hfm montecarlo --json -o bands.csv; hfm montecarlo --mode open --runs 20; \
    hfm montecarlo --target 0.1,0 --noise 0.01.\n\
    Exit codes: 0 ok, 1 run-time failure, 2 bad input, 3 the target is not reachable."
)]
pub struct MonteCarloArgs {
    #[command(flatten)]
    pub chain: ChainArgs,

    #[arg(long, value_name = "N", allow_negative_numbers = true, help_heading = "Monte-Carlo",
          help = format!("Number of runs [default: {DEFAULT_RUNS}]"))]
    pub runs: Option<usize>,

    /// Open loop (constant torque) or closed loop (radial PID) [default: closed]
    #[arg(long, value_enum, value_name = "MODE", help_heading = "Monte-Carlo")]
    pub mode: Option<ModeArg>,

    #[arg(long, value_name = "DEG", allow_negative_numbers = true, help_heading = "Monte-Carlo",
          help = format!("Step of the bands in swept polar angle, DEGREES [default: {}]",
                         num(DEFAULT_PHI_STEP_DEG)))]
    pub phi_step_deg: Option<f64>,

    #[command(flatten)]
    pub controller: ControllerArgs,

    #[command(flatten)]
    pub uncertainty: McUncertaintyArgs,

    /// Write the bands as CSV to this file (replaced only when the study
    /// succeeds); `-` is stdout. Without it no CSV is written
    #[arg(long, short, value_name = "FILE.csv", help_heading = "Output")]
    pub output: Option<OutputTarget>,

    /// Print the summary as one JSON document on stdout (else a summary on
    /// stderr)
    #[arg(long, help_heading = "Output")]
    pub json: bool,

    #[command(flatten)]
    pub solver: SolverArgs,

    #[command(flatten)]
    pub obstacles: crate::args::ObstacleArgs,

    #[command(flatten)]
    pub shard: ShardArgs,
}

/// Flags the study cannot honour: the PID's with the open loop.
pub(super) fn check_flags(a: &MonteCarloArgs, closed: bool) -> Result<()> {
    let c = &a.controller;
    let given = [
        ("--gains", c.gains.is_some()),
        ("--kp", c.kp.is_some()),
        ("--ki", c.ki.is_some()),
        ("--kd", c.kd.is_some()),
        ("--desired-torque", c.desired_torque.is_some()),
        ("--threshold", c.threshold.is_some()),
    ];
    match given.iter().find(|(_, g)| *g) {
        Some((flag, _)) if !closed => Err(UsageError(format!(
            "{flag} configures the PID: it has no effect with --mode open"
        ))
        .into()),
        _ => Ok(()),
    }
}

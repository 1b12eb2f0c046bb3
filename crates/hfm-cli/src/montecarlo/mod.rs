//! `hfm montecarlo`: the spread of the TCP over repeated runs with random
//! parameter error and noise (paper Sec. VI, Fig. 6 and 8: 50 runs).

mod render;

use crate::args::{num, ChainArgs, SolverArgs};
use crate::common::{self, FlagName, ModelJson};
use crate::control_args::{self, uncertainty_args, ControllerArgs};
use crate::control_json::{
    FeedForwardJson, LoopJson, PidJson, StartJson, UncertaintyJson, WatchJson,
};
use crate::exit::UsageError;
use crate::shard::{self, ShardArgs, Work};
use anyhow::Result;
use clap::{Args, ValueEnum};
use hfm_core::analysis::Distribution;
use hfm_core::control::montecarlo::RunPart;
use hfm_core::control::results::{
    monte_carlo_merged, monte_carlo_part, run_monte_carlo, Spread, TargetApproach,
};
use hfm_core::control::spec::MonteCarloSpec;
use hfm_io::tables::bands::write_bands;
use hfm_io::OutputTarget;
use serde::Serialize;
use std::time::Instant;

/// Default step of the bands, deg.
pub use hfm_core::control::spec::DEFAULT_PHI_STEP_DEG;
/// The paper's number of runs.
pub use hfm_core::control::spec::DEFAULT_RUNS;
/// The paper's largest spread, cm (Sec. VI).
pub const PAPER_MAX_SPREAD_CM: f64 = 0.93;
/// The paper's largest spread, % of the manipulator's length.
pub const PAPER_MAX_SPREAD_PCT: f64 = 6.11;
/// The paper's mean spread, cm.
pub const PAPER_MEAN_SPREAD_CM: f64 = 0.2978;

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

#[derive(Debug, Clone, Serialize)]
struct Parameters {
    #[serde(flatten)]
    model: ModelJson,
    start: StartJson,
    mode: &'static str,
    runs: usize,
    seed: u64,
    feed_forward: FeedForwardJson,
    /// Closed loop only.
    desired_torque: Option<f64>,
    /// Closed loop only.
    pid: Option<PidJson>,
    #[serde(rename = "loop")]
    loop_: LoopJson,
    uncertainty: UncertaintyJson,
    watch: WatchJson,
    phi_step_deg: f64,
}

#[derive(Debug, Clone, Serialize)]
struct PaperJson {
    max_spread_cm: f64,
    max_spread_pct_of_length: f64,
    mean_spread_cm: f64,
}

#[derive(Debug, Clone, Serialize)]
struct Report {
    version: &'static str,
    command: &'static str,
    parameters: Parameters,
    spread: Spread,
    paper: PaperJson,
    /// Swept angle, deg (closed loop only).
    convergence_angle_deg: Option<Distribution>,
    /// |TCP - target| where the run passes the target's polar angle, m
    /// (with --target only).
    miss_distance: Option<Distribution>,
    /// The nearest approach and the TCP at the nominal arrival (with
    /// --target only).
    approach: Option<TargetApproach>,
    output: Option<String>,
    threads: usize,
    wall_time: f64,
}

/// Run the subcommand.
pub fn run(a: &MonteCarloArgs) -> Result<()> {
    run_with(a, Work::of(&a.shard))
}

/// Run the subcommand on `work`: the whole study, a shard of its runs, or
/// the runs of a merge's parts.
pub fn run_with(a: &MonteCarloArgs, work: Work<RunPart>) -> Result<()> {
    let setup = common::setup_among(&a.chain, &a.solver, &a.obstacles)?;
    let mut m = control_args::map(&a.controller, &setup)?;
    a.uncertainty.apply(&mut m);
    m.validate()?;
    let d = MonteCarloSpec::default();
    let mc = MonteCarloSpec {
        runs: a.runs.unwrap_or(d.runs),
        closed: a.mode.map_or(d.closed, |mode| mode == ModeArg::Closed),
        phi_step_deg: a.phi_step_deg.unwrap_or(d.phi_step_deg),
    };
    let names = [
        FlagName::new("runs", "--runs", ""),
        FlagName::new("phi_step_deg", "--phi-step-deg", "deg"),
    ];
    mc.validate().map_err(|e| common::spec_error(e, &names))?;
    check_flags(a, mc.closed)?;
    common::check_outputs(a.json, &[("--output", a.output.as_ref())])?;
    let study = shard::study_of(&(&setup.chain, &setup.start, &m.spec, &mc));
    let clock = Instant::now();
    let mode = mode_name(mc.closed);
    let threads = rayon::current_num_threads();
    if let Work::Shard(s) = work {
        let output = shard::part_output(a.output.as_ref())?;
        let n = s.items(mc.runs).count();
        let pb = common::spinner(&format!(
            "{n} of {} {mode} runs on {threads} threads",
            mc.runs
        ));
        let parts = monte_carlo_part(&setup.chain, &setup.start, &m.spec, &mc, s);
        pb.finish_and_clear();
        let parts = parts
            .map_err(|e| m.error(e, "the Monte-Carlo study failed"))?
            .map_err(|u| control_args::unreachable(&m.spec, u))?;
        return shard::write(
            "montecarlo",
            s,
            mc.runs,
            study,
            parts,
            output,
            a.json,
            clock,
        );
    }
    let out = common::open(a.output.as_ref())?;
    let run = match work {
        Work::Merged {
            results,
            study: parts_study,
        } => {
            shard::check_study(&parts_study, &study)?;
            monte_carlo_merged(&setup.chain, &setup.start, &m.spec, &mc, results)
        }
        _ => {
            let pb = common::spinner(&format!("{} {mode} runs on {threads} threads", mc.runs));
            let run = run_monte_carlo(&setup.chain, &setup.start, &m.spec, &mc);
            pb.finish_and_clear();
            run
        }
    };
    let run = run
        .map_err(|e| m.error(e, "the Monte-Carlo study failed"))?
        .map_err(|u| control_args::unreachable(&m.spec, u))?;
    let wall = clock.elapsed().as_secs_f64();
    let (s, p) = (&m.spec, &run.prepared);
    common::commit(out, |w| {
        write_bands(w, &run.bands, mc.phi_step_deg, p.tau0.signum())
    })?;

    let report = Report {
        version: common::VERSION,
        command: "montecarlo",
        parameters: Parameters {
            model: ModelJson::of(&setup.scenario),
            start: StartJson::of(&setup.start),
            mode,
            runs: mc.runs,
            seed: s.seed,
            feed_forward: FeedForwardJson::of(s, p),
            desired_torque: mc.closed.then_some(p.desired),
            pid: mc.closed.then(|| PidJson::of(s, m.preset)),
            loop_: LoopJson::of(&s.loop_options),
            uncertainty: UncertaintyJson::of(&s.uncertainty, s.seed),
            watch: WatchJson::of(s, p.watch),
            phi_step_deg: mc.phi_step_deg,
        },
        spread: run.spread,
        paper: PaperJson {
            max_spread_cm: PAPER_MAX_SPREAD_CM,
            max_spread_pct_of_length: PAPER_MAX_SPREAD_PCT,
            mean_spread_cm: PAPER_MEAN_SPREAD_CM,
        },
        convergence_angle_deg: run.convergence_angle_deg,
        miss_distance: run.miss_distance,
        approach: run.approach,
        output: a.output.as_ref().map(ToString::to_string),
        threads,
        wall_time: wall,
    };
    if a.json {
        common::print_json(&report)
    } else {
        common::eprint(&render::human(&report));
        Ok(())
    }
}

fn mode_name(closed: bool) -> &'static str {
    if closed {
        "closed"
    } else {
        "open"
    }
}

/// Flags the study cannot honour: the PID's with the open loop.
fn check_flags(a: &MonteCarloArgs, closed: bool) -> Result<()> {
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

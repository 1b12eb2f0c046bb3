//! `hfm montecarlo`: the spread of the TCP over repeated runs with random
//! parameter error and noise (paper Sec. VI, Fig. 6 and 8: 50 runs).

use crate::args::{num, ChainArgs, SolverArgs};
use crate::common::{self, ModelJson};
use crate::controller::{
    self, uncertainty_args, ControllerArgs, FeedForwardJson, LoopJson, PidJson, UncertaintyJson,
    WatchJson,
};
use crate::exit::UsageError;
use anyhow::{Context, Result};
use clap::{Args, ValueEnum};
use hfm_core::analysis::Distribution;
use hfm_core::control::montecarlo::Bands;
use hfm_core::control::noise::Uncertainty;
use hfm_core::control::results::{monte_carlo_prepared, Spread};
use hfm_core::control::spec::MonteCarloSpec;
use hfm_io::{format_f64, OutputTarget};
use serde::Serialize;
use std::io::{self, Write};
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
    passes the target's polar angle). The scenario file gives the \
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
}

#[derive(Debug, Clone, Serialize)]
struct StartJson {
    theta0: Vec<f64>,
    omega0: Vec<f64>,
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
    output: Option<String>,
    threads: usize,
    wall_time: f64,
}

/// Run the subcommand.
pub fn run(a: &MonteCarloArgs) -> Result<()> {
    let setup = common::setup(&a.chain, &a.solver)?;
    let s = controller::settings(&a.controller, &setup)?;
    let uncertainty: Uncertainty = a.uncertainty.resolve()?;
    let runs = a.runs.unwrap_or(DEFAULT_RUNS);
    if runs == 0 {
        return Err(UsageError("--runs 0: must be at least 1".into()).into());
    }
    let step_deg = a.phi_step_deg.unwrap_or(DEFAULT_PHI_STEP_DEG);
    if !(step_deg > 0.0 && step_deg.to_radians() < 1.0) {
        return Err(UsageError(format!(
            "--phi-step-deg {step_deg}: must lie in (0, {:.4}) deg (below 1 rad)",
            1f64.to_degrees()
        ))
        .into());
    }
    let mode = a.mode.unwrap_or(ModeArg::Closed);
    check_flags(a, mode, &s)?;
    common::check_outputs(a.json, &[("--output", a.output.as_ref())])?;
    let out = common::open(a.output.as_ref())?;

    let clock = Instant::now();
    let spec = s.spec(uncertainty, &setup)?;
    let (ff, prepared) = controller::prepare(&spec, &setup)?;
    let (tau0, desired, watch) = (prepared.tau0, prepared.desired, prepared.watch);
    let mc = MonteCarloSpec {
        runs,
        closed: mode == ModeArg::Closed,
        phi_step_deg: step_deg,
    };
    let pb = common::spinner(&format!(
        "{runs} {} runs on {} threads",
        mode_name(mode),
        rayon::current_num_threads()
    ));
    let run = monte_carlo_prepared(&setup.chain, &setup.start, &spec, &mc, prepared);
    pb.finish_and_clear();
    let run = run.context("the Monte-Carlo study failed")?;
    let wall = clock.elapsed().as_secs_f64();
    common::commit(out, |w| write_bands(w, &run.bands, step_deg, tau0.signum()))?;

    let report = Report {
        version: common::VERSION,
        command: "montecarlo",
        parameters: Parameters {
            model: ModelJson::of(&setup.scenario),
            start: StartJson {
                theta0: setup.start.theta.clone(),
                omega0: setup.start.omega.clone(),
            },
            mode: mode_name(mode),
            runs,
            seed: s.seed,
            feed_forward: ff,
            desired_torque: (mode == ModeArg::Closed).then_some(desired),
            pid: (mode == ModeArg::Closed).then(|| s.pid_json()),
            loop_: s.loop_json(),
            uncertainty: controller::uncertainty_json(&uncertainty, s.seed),
            watch: controller::watch_json(&s, watch),
            phi_step_deg: step_deg,
        },
        spread: run.spread,
        paper: PaperJson {
            max_spread_cm: PAPER_MAX_SPREAD_CM,
            max_spread_pct_of_length: PAPER_MAX_SPREAD_PCT,
            mean_spread_cm: PAPER_MEAN_SPREAD_CM,
        },
        convergence_angle_deg: run.convergence_angle_deg,
        miss_distance: run.miss_distance,
        output: a.output.as_ref().map(ToString::to_string),
        threads: rayon::current_num_threads(),
        wall_time: wall,
    };
    if a.json {
        common::print_json(&report)
    } else {
        common::eprint(&human(&report));
        Ok(())
    }
}

fn mode_name(m: ModeArg) -> &'static str {
    match m {
        ModeArg::Open => "open",
        ModeArg::Closed => "closed",
    }
}

/// Flags the study cannot honour.
fn check_flags(a: &MonteCarloArgs, mode: ModeArg, _s: &controller::Settings) -> Result<()> {
    let c = &a.controller;
    if mode == ModeArg::Open {
        let given = [
            ("--gains", c.gains.is_some()),
            ("--kp", c.kp.is_some()),
            ("--ki", c.ki.is_some()),
            ("--kd", c.kd.is_some()),
            ("--desired-torque", c.desired_torque.is_some()),
            ("--threshold", c.threshold.is_some()),
        ];
        if let Some((flag, _)) = given.iter().find(|(_, g)| *g) {
            return Err(UsageError(format!(
                "{flag} configures the PID: it has no effect with --mode open"
            ))
            .into());
        }
    }
    Ok(())
}

fn write_bands(w: &mut impl Write, b: &Bands, step_deg: f64, sign: f64) -> io::Result<()> {
    w.write_all(b"phi_deg,mean_x,mean_y,spread\n")?;
    for k in 0..b.phi.len() {
        if !(b.spread[k].is_finite() && b.mean[k][0].is_finite() && b.mean[k][1].is_finite()) {
            continue;
        }
        writeln!(
            w,
            "{},{},{},{}",
            format_f64(k as f64 * step_deg * sign),
            format_f64(b.mean[k][0]),
            format_f64(b.mean[k][1]),
            format_f64(b.spread[k])
        )?;
    }
    Ok(())
}

fn human(r: &Report) -> String {
    let p = &r.parameters;
    let u = &p.uncertainty;
    let sp = &r.spread;
    let desired = p.desired_torque.map_or(String::new(), |d| {
        format!(", desired path {} N m", common::short(d))
    });
    let mut out = format!(
        "Monte-Carlo: {} {}-loop runs, tau0 = {} N m{desired}; param error {} %, torque noise \
         {} %, measurement noise {} %, mocap noise {} m; seed {}; {} threads, {:.2} s\n",
        p.runs,
        p.mode,
        common::short(p.feed_forward.torque),
        common::short(100.0 * u.param_error),
        common::short(100.0 * u.torque_noise),
        common::short(100.0 * u.measurement_noise),
        num(u.mocap_noise),
        u.seed,
        r.threads,
        r.wall_time
    );
    out.push_str(&format!(
        "TCP spread sqrt(var x + var y) at {} of {} angles (every {} deg):\n\
         \x20 max  {:.4} cm = {:.2} % of the length {} m{}   (paper: {} cm = {} %)\n\
         \x20 mean {:.4} cm = {:.2} %   (paper: {} cm)\n",
        sp.angles,
        sp.angles_total,
        num(p.phi_step_deg),
        sp.max_cm,
        sp.max_pct_of_length,
        common::short(sp.chain_length),
        sp.max_at_deg
            .map_or(String::new(), |d| format!(" at {} deg", common::short(d))),
        num(r.paper.max_spread_cm),
        num(r.paper.max_spread_pct_of_length),
        sp.mean_cm,
        sp.mean_pct_of_length,
        num(r.paper.mean_spread_cm),
    ));
    let dist = |d: &Distribution, scale: f64, unit: &str, never: &str| {
        let f = |v: Option<f64>| v.map_or_else(|| "-".into(), |x| format!("{:.3}", x * scale));
        format!(
            "median {} {unit}, p10 {}, p90 {}; {never} in {} of {} runs\n",
            f(d.median),
            f(d.p10),
            f(d.p90),
            d.never,
            d.runs
        )
    };
    if let Some(d) = &r.convergence_angle_deg {
        out.push_str("convergence angle: ");
        out.push_str(&dist(d, 1.0, "deg", "never converged"));
    }
    if let Some(d) = &r.miss_distance {
        out.push_str("miss distance to the target: ");
        out.push_str(&dist(d, 1e3, "mm", "never passed its angle"));
    }
    if let Some(o) = &r.output {
        out.push_str(&format!("bands written to {o}\n"));
    }
    out
}

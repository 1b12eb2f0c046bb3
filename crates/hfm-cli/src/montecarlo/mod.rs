//! `hfm montecarlo`: the spread of the TCP over repeated runs with random
//! parameter error and noise (paper Sec. VI, Fig. 6 and 8: 50 runs).

mod args;
mod render;

pub use args::MonteCarloArgs;

use crate::common::{self, FlagName, ModelJson};
use crate::control_args;
use crate::control_json::{
    FeedForwardJson, LoopJson, PidJson, StartJson, UncertaintyJson, WatchJson,
};
use crate::shard::{self, Work};
use anyhow::Result;
use args::{check_flags, ModeArg};
use hfm_core::analysis::Distribution;
use hfm_core::control::montecarlo::RunPart;
use hfm_core::control::results::{
    monte_carlo_merged, monte_carlo_part, run_monte_carlo, Spread, TargetApproach,
};
use hfm_core::control::spec::MonteCarloSpec;
use hfm_io::tables::bands::write_bands;
use serde::Serialize;
use std::time::Instant;

/// The paper's largest spread, cm (Sec. VI).
pub const PAPER_MAX_SPREAD_CM: f64 = 0.93;
/// The paper's largest spread, % of the manipulator's length.
pub const PAPER_MAX_SPREAD_PCT: f64 = 6.11;
/// The paper's mean spread, cm.
pub const PAPER_MEAN_SPREAD_CM: f64 = 0.2978;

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

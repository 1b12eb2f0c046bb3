//! `hfm plan`: a torque that switches once (two constant segments on the
//! 250 Hz control grid) whose TCP path passes through a target, also one
//! that no constant torque reaches. Flags -> [`PlanOptions`] -> one call of
//! [`run_plan_study`] (the search, the chosen plan re-simulated, its Monte Carlo) -> JSON / a
//! plan file (hfm-io).

use crate::args::{num, parse_list, ChainArgs, List, SolverArgs};
use crate::common::{self, ModelJson};
use crate::exit::{usage, Infeasible};
use anyhow::Result;
use clap::Args;
use hfm_core::analysis::plan::{Objective, PlanOptions};
use hfm_core::control::plan::{run_plan_study, PlanMonteCarloSpec, PlanStudy};
use hfm_io::plan::{describe, plan_to_toml};
use hfm_io::OutputTarget;
use serde::Serialize;
use std::io::Write;
use std::time::Instant;

#[derive(Debug, Clone, Args)]
#[command(
    about = "Plan a torque that switches once to bring the TCP through a target",
    after_help = "The search: first torques (--first-grid per sign, geometric in the range), \
    switching times every --switch-step s up to --max-switch s (on the 250 Hz control grid), \
    and from each switch the second torque solved as the reach solver does among pegs (the \
    path's nearest approach to the target, bracketed and solved on the torque). Plans are \
    listed by --objective (the earliest passage by default); the first is chosen and re-simulated with DOP853 at rtol = \
    atol = 1e-12 (miss_distance). For the earliest passage the paths are first traced only to a \
    horizon (2 x --switch-step, doubled until a plan passes within it: JSON `horizon`, s), so \
    `plans` lists those passing within it; --all searches the whole paths.\n\
    Examples: hfm plan --target 0,0.03 --json; hfm plan --target 0,0 -o plan.toml.\n\
    Exit codes: 0 ok, 1 run-time failure, 2 bad input, 3 no plan found (the nearest is named)."
)]
pub struct PlanArgs {
    #[command(flatten)]
    pub chain: ChainArgs,

    /// The target, m: x,y in the plane of the chain
    #[arg(long, value_name = "X,Y", value_parser = parse_list, allow_hyphen_values = true,
          required = true, help_heading = "Target")]
    pub target: List,

    #[arg(long, value_name = "LO,HI", value_parser = parse_list, allow_hyphen_values = true,
          help_heading = "Target",
          help = format!("Torque limits, N m [default: {},{}]",
                         num(dflt().reach.torque_range.0), num(dflt().reach.torque_range.1)))]
    pub torque_range: Option<List>,

    #[arg(long, value_name = "N", help_heading = "Search",
          help = format!("First torques per sign [default: {}]", dflt().first_grid))]
    pub first_grid: Option<usize>,

    /// Random first torques added to the grid's (a random sign, a
    /// log-uniform magnitude over the grid's span) [default: 0]
    #[arg(long, value_name = "N", help_heading = "Search")]
    pub random_firsts: Option<usize>,

    /// Seed of the random first torques [default: 0]
    #[arg(
        long,
        value_name = "SEED",
        requires = "random_firsts",
        help_heading = "Search"
    )]
    pub search_seed: Option<u64>,

    #[arg(long, value_name = "S", allow_negative_numbers = true, help_heading = "Search",
          help = format!("Step of the switching times, s, a multiple of 1/250 s [default: {}]",
                         num(dflt().switch_step)))]
    pub switch_step: Option<f64>,

    #[arg(long, value_name = "S", allow_negative_numbers = true, help_heading = "Search",
          help = format!("Latest switching time, s [default: {}]", num(dflt().max_switch)))]
    pub max_switch: Option<f64>,

    #[arg(long, value_name = "K", help_heading = "Search",
          help = format!("Segments per plan, 1 to 8: 1 (a constant torque, as hfm reach), 2 or 3 \
                          on the grid (3: slower by the grid's size), more continued from the \
                          grid's best plans one segment at a time [default: {}]",
                         dflt().segments))]
    pub segments: Option<usize>,

    /// The most segments searched on the grid, 1 to 3; a plan of more
    /// --segments is continued from the grid's best plans [default: 3 for
    /// --objective time, 2 for peak and speed (their three-segment grid
    /// traces every path whole: minutes)]
    #[arg(long, value_name = "N", help_heading = "Search")]
    pub grid_segments: Option<usize>,

    /// Which plan is chosen: time (the earliest passage), peak (the smallest
    /// peak torque) or speed (the lowest TCP speed at the target, for
    /// grasping); ties go to the earliest [default: time]
    #[arg(long, value_name = "OBJECTIVE", help_heading = "Search")]
    pub objective: Option<String>,

    /// Keep only plans whose TCP passes the target at most this fast, m/s
    /// (none left: exit 3 with the slowest speed found) [default: any]
    #[arg(
        long,
        value_name = "M/S",
        allow_negative_numbers = true,
        help_heading = "Search"
    )]
    pub max_speed: Option<f64>,

    /// Keep only plans whose TCP never moves faster than this from the start
    /// to the passage, m/s (each plan replayed; none left: exit 3 with the
    /// least found) [default: any]
    #[arg(
        long,
        value_name = "M/S",
        allow_negative_numbers = true,
        help_heading = "Search"
    )]
    pub max_path_speed: Option<f64>,

    /// Smooth the switches: each becomes a raised-cosine ramp of this long,
    /// s, a multiple of 1/250 s (a staircase on the control grid, as the rig
    /// plays it), the last torque solved again to pass the target [default:
    /// steps]
    #[arg(
        long,
        value_name = "S",
        allow_negative_numbers = true,
        help_heading = "Search"
    )]
    pub ramp: Option<f64>,

    /// The latest passage sought, s from the start: every last segment's
    /// path is traced at most to it [default: with --objective time, 2 x
    /// --switch-step doubled until a plan passes within it; else the whole
    /// first cycle]
    #[arg(
        long,
        value_name = "S",
        allow_negative_numbers = true,
        help_heading = "Search",
        conflicts_with = "all"
    )]
    pub horizon: Option<f64>,

    /// Trace every last path to the end of its first cycle (rest against a
    /// peg, or 30 s) and list every plan found, also for --objective time
    /// (slower: no deepening horizon)
    #[arg(long, help_heading = "Search")]
    pub all: bool,

    #[arg(long, value_name = "N", help_heading = "Search",
          help = format!("Second torques per sign in the bracketing grid [default: {}]",
                         dflt().reach.grid))]
    pub bracket_count: Option<usize>,

    /// Monte Carlo of the chosen plan: this many runs on plants with the
    /// paper's 5 % parameter error and 2 % noise on torque and measurement,
    /// each measured by its nearest approach to the target
    #[arg(long, value_name = "N", help_heading = "Robustness")]
    pub runs: Option<usize>,

    /// Track the plan's nominal path with the radial PID in the Monte Carlo
    /// (else open loop)
    #[arg(long, requires = "runs", help_heading = "Robustness")]
    pub closed: bool,

    /// Choose the tracking gains for this plan first: the default gains
    /// scaled by 0, 1/16, .., 4 (0 = open loop), the scale of the least
    /// median nearest approach over --runs tuning plants of another seed;
    /// the Monte Carlo then runs with them (JSON `gain_tuning`)
    #[arg(long, requires = "closed", help_heading = "Robustness")]
    pub tune_gains: bool,

    /// Seed of the Monte Carlo's perturbations and noise [default: 0]
    #[arg(
        long,
        value_name = "SEED",
        requires = "runs",
        help_heading = "Robustness"
    )]
    pub seed: Option<u64>,

    /// Write the chosen plan as a plan file (TOML, `[[segments]]`); `-` is stdout
    #[arg(long, short, value_name = "FILE.toml", help_heading = "Output")]
    pub output: Option<OutputTarget>,

    /// Print the result as one JSON document on stdout (else a summary on stderr)
    #[arg(long, help_heading = "Output")]
    pub json: bool,

    #[command(flatten)]
    pub solver: SolverArgs,

    #[command(flatten)]
    pub obstacles: crate::args::ObstacleArgs,
}

fn dflt() -> PlanOptions {
    PlanOptions::default()
}

#[derive(Serialize)]
struct Report {
    version: &'static str,
    command: &'static str,
    #[serde(flatten)]
    study: PlanStudy,
    parameters: serde_json::Value,
    output: Option<String>,
    wall_time: f64,
}

/// Run the subcommand.
pub fn run(a: &PlanArgs) -> Result<()> {
    let setup = common::setup_among(&a.chain, &a.solver, &a.obstacles)?;
    let (x, y) = common::pair(&a.target, "--target", "X,Y")?;
    if !(x.is_finite() && y.is_finite()) {
        return Err(usage(format!("--target {x},{y}: must be finite (m)")));
    }
    let mut o = dflt();
    if let Some(r) = &a.torque_range {
        o.reach.torque_range = common::pair(r, "--torque-range", "LO,HI")?;
    }
    o.first_grid = a.first_grid.unwrap_or(o.first_grid);
    o.random_firsts = a.random_firsts.unwrap_or(o.random_firsts);
    o.search_seed = a.search_seed.unwrap_or(o.search_seed);
    o.switch_step = a.switch_step.unwrap_or(o.switch_step);
    o.max_switch = a.max_switch.unwrap_or(o.max_switch);
    o.reach.grid = a.bracket_count.unwrap_or(o.reach.grid);
    o.segments = a.segments.unwrap_or(o.segments);
    o.grid_segments = a.grid_segments.or(o.grid_segments);
    o.max_speed = a.max_speed.or(o.max_speed);
    o.max_path_speed = a.max_path_speed.or(o.max_path_speed);
    o.horizon = a.horizon.or(o.horizon);
    o.ramp = a.ramp.or(o.ramp);
    o.deepen = o.deepen && !a.all;
    if let Some(name) = &a.objective {
        o.objective = Objective::parse(name)
            .ok_or_else(|| usage(format!("--objective {name}: must be time, peak or speed")))?;
    }
    o.reach.solver = setup.scenario.solver;
    common::check_outputs(a.json, &[("--output", a.output.as_ref())])?;
    let out = common::open(a.output.as_ref())?;
    let clock = Instant::now();
    let pb = common::spinner(&format!(
        "planning {} segments to ({}, {}) m",
        o.segments,
        num(x),
        num(y)
    ));
    let mc = a.runs.map(|runs| PlanMonteCarloSpec {
        runs,
        closed: a.closed,
        tune_gains: a.tune_gains,
        seed: a.seed.unwrap_or(0),
        ..PlanMonteCarloSpec::default()
    });
    let result = run_plan_study(&setup.chain, &setup.start, [x, y], &o, mc.as_ref());
    pb.finish_and_clear();
    let study = result.map_err(|e| match e {
        e @ hfm_core::Error::InvalidOption { .. } => common::option_error(e),
        e => anyhow::Error::new(e).context("planning"),
    })?;
    let run = &study.run;
    let parameters = serde_json::json!({
        "model": ModelJson::of(&setup.scenario),
        "torque_range": o.reach.torque_range,
        "first_grid": o.first_grid,
        "random_firsts": o.random_firsts,
        "search_seed": o.search_seed,
        "switch_step": o.switch_step,
        "max_switch": o.max_switch,
        "bracket_count": o.reach.grid,
        "segments": o.segments,
        "grid_segments": o.grid_depth(),
        "horizon": o.horizon,
        "max_speed": o.max_speed,
        "max_path_speed": o.max_path_speed,
        "ramp": o.ramp,
        "deepen": o.deepen,
    });
    let failure = run.unreachable.as_ref().map(|reason| {
        let near = run.nearest.as_ref().map_or(String::new(), |(p, pt, d)| {
            format!(
                "; the nearest passage, {d:.3e} m away at ({:.4}, {:.4}) m: {}",
                pt[0],
                pt[1],
                describe(p)
            )
        });
        format!("({}, {}) m: {reason}{near}", num(x), num(y))
    });
    let mut written = None;
    match (run.plans.first(), run.miss_distance) {
        (Some(best), Some(miss)) => {
            let comment = format!(
                "hfm plan (hfm {}) to ({}, {}) m: passage at {} s, miss {:.2e} m",
                common::VERSION,
                num(x),
                num(y),
                num(best.passage_time),
                miss
            );
            let text = plan_to_toml(&best.plan, &comment);
            common::commit(out, |w| w.write_all(text.as_bytes()))?;
            written = a.output.as_ref().map(ToString::to_string);
            if !a.json {
                common::eprint(&format!(
                    "{} plans found{} in {:.1} s; the first by {}: {}; passes ({}, {}) m at {} s \
                     at {:.3} m/s{} (peak torque {} N m), {:.2e} m away re-simulated at rtol \
                     1e-12\n",
                    run.plans.len(),
                    run.horizon
                        .map_or(String::new(), |h| format!(" passing within {} s", num(h))),
                    clock.elapsed().as_secs_f64(),
                    o.objective.name(),
                    describe(&best.plan),
                    num(x),
                    num(y),
                    num(best.passage_time),
                    best.speed,
                    best.top_speed.map_or(String::new(), |v| format!(
                        ", at most {v:.3} m/s on the way"
                    )),
                    num(best.peak_torque),
                    miss
                ));
                if let Some(g) = &study.gain_tuning {
                    let medians: Vec<String> = (g.scales.iter().zip(&g.medians))
                        .map(|(s, m)| format!("{} x: {:.2} mm", num(*s), 1e3 * m))
                        .collect();
                    common::eprint(&format!(
                        "tracking gains tuned on {} plants of seed {}: median nearest approach {}; \
                         chosen {} x the default (Kp {} N m/m, Ki {} N m/(m s))\n",
                        g.runs,
                        g.seed,
                        medians.join(", "),
                        num(g.scale),
                        num(g.gains.kp),
                        num(g.gains.ki)
                    ));
                }
                if let Some(m) = &study.monte_carlo {
                    common::eprint(&format!(
                        "{} runs {} (5 % parameter error, 2 % noise): nearest approach to the \
                         target median {:.2} mm, 90 % {:.2} mm, max {:.2} mm; passage points \
                         spread {:.2} mm\n",
                        m.distances.len(),
                        if m.closed {
                            "tracking the nominal path"
                        } else {
                            "open loop"
                        },
                        1e3 * m.distance.median.unwrap_or(f64::NAN),
                        1e3 * m.distance.p90.unwrap_or(f64::NAN),
                        1e3 * m.max_distance,
                        1e3 * m.spread
                    ));
                }
            }
        }
        // No plan: the output is left as it was.
        _ => drop(out),
    }
    let report = Report {
        study,
        version: common::VERSION,
        command: "plan",
        parameters,
        output: written,
        wall_time: clock.elapsed().as_secs_f64(),
    };
    if a.json {
        common::print_json(&report)?;
    }
    match failure {
        None => Ok(()),
        Some(msg) => Err(Infeasible(msg).into()),
    }
}

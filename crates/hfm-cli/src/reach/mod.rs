//! `hfm reach`: the constant torque whose first-cycle path passes through a
//! target (paper Sec. IV).

mod render;

mod batch;
mod inputs;

use inputs::{check_targets, parameters, spec, study, targets_of};

use render::{Answer, Report};

use crate::args::{num, parse_list, ChainArgs, List, SolverArgs};
use crate::common::{self, STARTS_HELP};
use crate::exit::Infeasible;
use crate::shard::{self, ShardArgs, Work};
use anyhow::{Context, Result};
use clap::{Args, ValueEnum};
use hfm_core::analysis::reach::{
    run_reach, solution_path, ReachResult, ReachRun, DEFAULT_GRID, DEFAULT_TOLERANCE,
};
use hfm_core::analysis::reach_batch::{reach_batch_merged, reach_batch_part};
use hfm_core::analysis::shard::Item;
use hfm_core::analysis::verify::VERIFY_WARN;
use hfm_core::analysis::ReachOptions;
use hfm_io::tables::cycle_path::write_path;
use hfm_io::OutputTarget;
use std::time::Instant;

/// The paper's simulated torque range, N m.
pub use hfm_core::control::spec::DEFAULT_REACH_RANGE as DEFAULT_RANGE;

/// Which solution to pick when several torques reach the target.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum Prefer {
    /// The earliest arrival
    Earliest,
    /// The smallest |torque|
    LeastTorque,
}

/// Find the constant torque whose first-cycle path passes through a target
/// point.
///
/// Every start (from rest) and both torque signs in the range are searched;
/// every solution is listed and one is chosen by --prefer.
///
/// For each start and sign the radius at which a path first reaches the
/// target's polar angle is bracketed on a grid of torques and solved to
/// --tolerance. Among pegs (--obstacle) paths may stop, reverse or wrap:
/// there the signed distance of the target from each path's nearest
/// approach is bracketed instead, over paths traced to the end of their first
/// cycle, to rest against a peg, or for at most 30 s. A target that no torque
/// reaches exits with code 3 and names why and the nearest point found.
impl From<Prefer> for hfm_core::analysis::verify::Prefer {
    fn from(p: Prefer) -> Self {
        match p {
            Prefer::Earliest => Self::Earliest,
            Prefer::LeastTorque => Self::LeastTorque,
        }
    }
}

#[derive(Debug, Clone, Args)]
#[command(
    after_help = "Arrival angles are the polar angle swept since the start, in \
    deg, signed like the torque. --verify traces the chosen torque again with \
    rtol = atol = 1e-12, samples 2e-6 m apart, and dop853 (or --method) and reports \
    the smallest distance from the target to that path; above 1e-4 m it warns. \
    The scenario file gives the chain, the start and the solver (and [run] \
    max_duration); its [input] and other [run] keys are not used.\n\
    A batch (--target repeated or --targets FILE.csv) searches every target as one and \
    reports each (JSON: count, reached, targets); its table (-o) has the columns index, \
    x, y, r (m), angle_deg, reachable, solutions, start, torque (N m), time (s), phi_deg, \
    radial_miss, verify_miss, nearest_x, nearest_y, nearest_distance (m); --shard I/N \
    splits its targets.\n\
    Examples: hfm reach --target 0.05,-0.1; hfm reach --target -0.1,-0.05 --starts 0,180 \
    --prefer least-torque --verify --json; hfm reach --targets grid.csv -o answers.parquet.\n\
    Exit codes: 0 ok, 1 run-time failure, 2 bad input, 3 the target is not reachable (a \
    batch: none of its targets)."
)]
pub struct ReachArgs {
    #[command(flatten)]
    pub chain: ChainArgs,

    /// The target, m: x,y in the plane of the chain (the motor axis at the
    /// origin, the chain at theta = 0 along -y); repeat it for a batch of
    /// targets
    #[arg(long, value_name = "X,Y", value_parser = parse_list, allow_hyphen_values = true,
          required_unless_present = "targets", help_heading = "Target")]
    pub target: Vec<List>,

    /// A batch of targets: a CSV file with columns x and y (m), one target
    /// per row (other columns are ignored); instead of --target
    #[arg(
        long,
        value_name = "FILE.csv",
        conflicts_with = "target",
        help_heading = "Target"
    )]
    pub targets: Option<std::path::PathBuf>,

    #[arg(long, value_name = "DEG[,DEG..]", value_parser = parse_list, allow_hyphen_values = true,
          conflicts_with_all = ["theta0", "omega0"], help_heading = "Target",
          help = format!("{STARTS_HELP} [default: 0, or the single start of --theta0/--omega0 \
                          or the scenario file's [start]]"))]
    pub starts: Option<List>,

    #[arg(long, value_name = "LO,HI", value_parser = parse_list, allow_hyphen_values = true,
          help_heading = "Target",
          help = format!("Torques tried, N m, both signs allowed [default: {},{}]",
                         num(DEFAULT_RANGE.0), num(DEFAULT_RANGE.1)))]
    pub torque_range: Option<List>,

    /// Which solution to choose when several reach the target
    #[arg(
        long,
        value_enum,
        value_name = "WHICH",
        default_value = "earliest",
        help_heading = "Target"
    )]
    pub prefer: Prefer,

    #[arg(long, value_name = "N", help_heading = "Accuracy",
          help = format!("Torques per sign in the bracketing grid [default: {}]",
                         DEFAULT_GRID))]
    pub bracket_count: Option<usize>,

    #[arg(long, value_name = "M", allow_negative_numbers = true, help_heading = "Accuracy",
          help = format!("Radial tolerance of a solution, m [default: {}]",
                         num(DEFAULT_TOLERANCE)))]
    pub tolerance: Option<f64>,

    #[arg(long, value_name = "S", allow_negative_numbers = true, help_heading = "Accuracy",
          help = format!("Give up a first cycle after this simulated time, s [default: {}]",
                         num(ReachOptions::default().max_duration)))]
    pub max_duration: Option<f64>,

    /// Re-simulate the chosen torque independently (see below) and report
    /// the miss distance
    #[arg(long, help_heading = "Accuracy")]
    pub verify: bool,

    /// Write the chosen torque's first-cycle path as CSV (t, x, y, r, phi)
    /// to this file; for a batch the table of targets (one row each, see
    /// below), as Parquet if the name ends in .parquet; `-` is stdout
    #[arg(long, short, value_name = "FILE.csv", help_heading = "Output")]
    pub output: Option<OutputTarget>,

    /// Print the result as one JSON document on stdout (else a summary on
    /// stderr); also when the target is unreachable
    #[arg(long, help_heading = "Output")]
    pub json: bool,

    #[command(flatten)]
    pub solver: SolverArgs,

    #[command(flatten)]
    pub obstacles: crate::args::ObstacleArgs,

    #[command(flatten)]
    pub shard: ShardArgs,
}

/// Run the subcommand.
pub fn run(a: &ReachArgs) -> Result<()> {
    run_with(a, Work::of(&a.shard))
}

/// Run the subcommand on `work`: the whole search (of one target or a
/// batch), a shard of a batch's targets, or a merge's answers.
pub fn run_with(a: &ReachArgs, work: Work<Item<ReachRun>>) -> Result<()> {
    let setup = common::setup_traced(&a.chain, &a.solver, &a.obstacles)?;
    let starts = common::resolve_starts(&setup, a.starts.as_ref(), &[0.0])?;
    let targets = targets_of(a)?;
    // The search is the same for every target: its spec once, from the
    // first; the others checked as targets.
    let (spec, names) = spec(a, &setup, targets[0].clone())?;
    check_targets(&targets[1..])?;
    let states: Vec<_> = starts.iter().map(|s| s.state.clone()).collect();
    let points: Vec<[f64; 2]> = targets.iter().map(|t| t.0).collect();
    if let Work::Shard(s) = work {
        let output = shard::part_output(a.output.as_ref())?;
        common::check_outputs(a.json, &[("--output", Some(output))])?;
        let clock = Instant::now();
        let study = study(&setup, &states, &spec, &points);
        let pb = common::progress_bar(s.items(points.len()).count() as u64, "reaching targets");
        let done = || pb.inc(1);
        let items = reach_batch_part(&setup.chain, &states, &spec, &points, s, &done);
        pb.finish_and_clear();
        let items = items.context("searching the torques")?;
        return shard::write(
            "reach",
            s,
            points.len(),
            study,
            items,
            output,
            a.json,
            clock,
        );
    }
    if a.targets.is_some() || targets.len() > 1 {
        return batch::run(a, &setup, &starts, &spec, &points, work);
    }
    common::check_outputs(a.json, &[("--output", a.output.as_ref())])?;
    let out = common::open(a.output.as_ref())?;
    let chain = &setup.chain;
    let ([x, y], (lo, hi)) = (spec.target, spec.options.torque_range);

    let clock = Instant::now();
    let pb = common::spinner(&format!(
        "searching torques in [{}, {}] N m for ({}, {}) m",
        num(lo),
        num(hi),
        num(x),
        num(y)
    ));
    let result = match work {
        Work::Merged {
            results,
            study: parts,
        } => {
            shard::check_study(&parts, &study(&setup, &states, &spec, &points))?;
            reach_batch_merged(1, results).map(|mut r| r.remove(0))
        }
        _ => run_reach(chain, &states, &spec),
    };
    pb.finish_and_clear();
    let run = result.map_err(|e| match e {
        hfm_core::Error::InvalidOption { .. } => common::spec_error(e, &names),
        e => anyhow::Error::new(e).context("searching the torque"),
    })?;
    let chosen = run.chosen_solution();
    let mut written = None;
    match chosen {
        Some(c) if out.is_some() => {
            let path = solution_path(chain, &states, &spec, c)
                .context("tracing the chosen path for --output")?;
            common::commit(out, |w| write_path(w, &path))?;
            written = a.output.as_ref().map(ToString::to_string);
        }
        // Unreachable: the output is left as it was.
        _ => drop(out),
    }
    let wall = clock.elapsed().as_secs_f64();

    let unreachable = match &run.result {
        ReachResult::Reached(_) => None,
        ReachResult::Unreachable { reason, nearest } => Some((reason.clone(), nearest.clone())),
    };
    let report = Report {
        version: common::VERSION,
        command: "reach",
        answer: Answer::of([x, y], &run),
        parameters: parameters(&setup, &starts, &spec),
        output: written,
        wall_time: wall,
    };

    if let Some(v) = report.answer.verify.as_ref().filter(|v| !v.ok) {
        common::eprint(&format!(
            "warning: --verify: the independent re-simulation misses the target by {:.3e} m \
             (more than {:e} m)\n",
            v.miss, VERIFY_WARN
        ));
    }
    if a.json {
        common::print_json(&report)?;
    } else if report.answer.reachable {
        common::eprint(&render::human(&report));
    }
    match unreachable {
        None => Ok(()),
        Some((reason, nearest)) => Err(Infeasible(common::unreachable_message(
            spec.target,
            &reason,
            nearest.as_ref(),
        ))
        .into()),
    }
}

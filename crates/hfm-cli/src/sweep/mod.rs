//! `hfm sweep`: a family of constant-torque first-cycle paths (paper Fig. 3,
//! 6), their smallest radii and where adjacent paths cross. The flags build
//! the core's [`hfm_core::analysis::SweepSpec`], [`hfm_core::analysis::sweep_spec::run_sweep`] computes every figure, this module
//! renders them: a table on stderr, JSON on stdout, the paths as CSV.

use crate::args::{list, num, parse_list, ChainArgs, List, SolverArgs};
use crate::common::{self, FlagName, STARTS_HELP};
use crate::shard::{self, ShardArgs, Work};
use anyhow::{Context, Result};
use clap::{Args, ValueEnum};
use hfm_core::analysis::path::{DEFAULT_MAX_DURATION, DEFAULT_MAX_SPACING};
use hfm_core::analysis::shard::Item;
use hfm_core::analysis::sweep_spec::{run_sweep_with_progress, sweep_merged, sweep_part};
use hfm_core::analysis::sweep_spec::{DEFAULT_COUNT, DEFAULT_STARTS_DEG, DEFAULT_TORQUE_RANGE};
use hfm_core::analysis::Member;
use hfm_core::analysis::{Spacing, SweepSpec, TorqueSet};
use hfm_io::OutputTarget;
use std::time::Instant;

mod render;

/// Spacing of `--torque-range`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum SpacingArg {
    /// Evenly spaced torques
    Lin,
    /// Evenly spaced in log |torque| (the range must lie on one side of 0)
    Log,
}

impl From<SpacingArg> for Spacing {
    fn from(s: SpacingArg) -> Self {
        match s {
            SpacingArg::Lin => Spacing::Lin,
            SpacingArg::Log => Spacing::Log,
        }
    }
}

/// Trace a family of constant-torque first-cycle paths: cycle times, smallest
/// radii and where adjacent paths cross.
///
/// Each path starts from rest and runs to the end of its first cycle (the
/// TCP's polar angle has advanced by 2 pi in the direction of the torque).
/// Reported: each path's cycle time and smallest radius, and where adjacent
/// paths (by |torque|, per start and torque sign) first cross.
///
/// The non-intersecting window is [0, w]: the polar angles over which no
/// adjacent pair crosses (the paper's "effective workspace", 0..180 deg).
/// Radii are compared at equal polar angle, with a noise threshold of 1e-3 of
/// the chain's reach. Units are SI (m, s, N m, rad), except where a flag or
/// a field says deg.
#[derive(Debug, Clone, Args)]
#[command(
    after_help = "The CSV (only with --output) is long-format: one row per \
    sample, columns torque (N m), start (index into the starts of the JSON), t (s), \
    x, y, r (m, TCP), phi (rad, TCP polar angle swept since the start). The scenario \
    file gives the chain, the start and the solver (and [run] max_duration); its \
    [input] and other [run] keys are not used.\n\
    Examples: hfm sweep --json -o paths.csv; hfm sweep --torque-range -0.3,0.3 --count 12; \
    hfm sweep --torques 0.02,0.05 --starts 0,90.\n\
    Exit codes: 0 ok, 1 run-time failure, 2 bad input, 3 infeasible."
)]
pub struct SweepArgs {
    #[command(flatten)]
    pub chain: ChainArgs,

    /// Explicit torques, N m, comma-separated (positive: counter-clockwise);
    /// instead of --torque-range
    #[arg(long, value_name = "T[,T..]", value_parser = parse_list, allow_hyphen_values = true,
          conflicts_with_all = ["torque_range", "count", "spacing"], help_heading = "Torques")]
    pub torques: Option<List>,

    #[arg(long, value_name = "LO,HI", value_parser = parse_list, allow_hyphen_values = true,
          help_heading = "Torques",
          help = format!("Torque range, N m, both ends included [default: {},{}, the paper's \
                          experiments]", num(DEFAULT_TORQUE_RANGE.0), num(DEFAULT_TORQUE_RANGE.1)))]
    pub torque_range: Option<List>,

    #[arg(long, value_name = "K", help_heading = "Torques",
          help = format!("Number of torques in the range [default: {DEFAULT_COUNT}]"))]
    pub count: Option<usize>,

    #[arg(long, value_enum, value_name = "SPACING", help_heading = "Torques",
          help = format!("Spacing of the torques in the range [default: {}]",
                         Spacing::default().name()))]
    pub spacing: Option<SpacingArg>,

    #[arg(long, value_name = "DEG[,DEG..]", value_parser = parse_list, allow_hyphen_values = true,
          conflicts_with_all = ["theta0", "omega0"], help_heading = "Run",
          help = format!("{STARTS_HELP} [default: {}, or the single start of --theta0/--omega0 \
                          or the scenario file's [start]]", list(DEFAULT_STARTS_DEG)))]
    pub starts: Option<List>,

    /// Trace each path for this long, s, instead of to the end of its first
    /// cycle
    #[arg(
        long,
        value_name = "S",
        allow_negative_numbers = true,
        conflicts_with = "max_duration",
        help_heading = "Run"
    )]
    pub duration: Option<f64>,

    #[arg(long, value_name = "S", allow_negative_numbers = true, help_heading = "Run",
          help = format!("Give up a first cycle after this simulated time, s [default: {}]",
                         num(DEFAULT_MAX_DURATION)))]
    pub max_duration: Option<f64>,

    #[arg(long, value_name = "M", allow_negative_numbers = true, help_heading = "Run",
          help = format!("Largest distance between consecutive samples of a path, m \
                          [default: {}]", num(DEFAULT_MAX_SPACING)))]
    pub max_spacing: Option<f64>,

    /// Write the paths as CSV to this file (replaced only when the sweep
    /// succeeds); `-` is stdout. Without it no CSV is written
    #[arg(long, short, value_name = "FILE.csv", help_heading = "Output")]
    pub output: Option<OutputTarget>,

    /// Print the summary as one JSON document on stdout (else a table on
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

/// The spec of the flags: a flag left out keeps the spec's default (the
/// scenario file's `[run] max_duration` comes before it).
fn spec_of(a: &SweepArgs, setup: &common::Setup) -> Result<SweepSpec> {
    let d = SweepSpec::default();
    let torques = match (&a.torques, &a.torque_range) {
        (Some(List(v)), _) => TorqueSet::List(v.clone()),
        (None, range) => {
            let (lo, hi) = match range {
                Some(r) => common::pair(r, "--torque-range", "LO,HI")?,
                None => DEFAULT_TORQUE_RANGE,
            };
            TorqueSet::Range {
                lo,
                hi,
                count: a.count.unwrap_or(DEFAULT_COUNT),
                spacing: a.spacing.map_or_else(Spacing::default, Spacing::from),
            }
        }
    };
    Ok(SweepSpec {
        torques,
        starts_deg: a.starts.as_ref().map_or(d.starts_deg, |l| l.0.clone()),
        duration: a.duration,
        max_duration: common::max_duration(setup, a.max_duration)?,
        max_spacing: a.max_spacing.unwrap_or(d.max_spacing),
    })
}

/// A bad field of the spec as a usage error naming its flag.
fn flag_error(e: hfm_core::Error, spec: &SweepSpec) -> anyhow::Error {
    let starts = FlagName::list("starts_deg", "--starts", list(&spec.starts_deg), "deg");
    let torques = match &spec.torques {
        TorqueSet::List(v) => FlagName::list("torques", "--torques", list(v), "N m"),
        TorqueSet::Range { lo, hi, .. } => {
            let given = format!("{},{}", num(*lo), num(*hi));
            FlagName::list("torque_range", "--torque-range", given, "N m")
        }
    };
    common::spec_error(e, &[starts, torques])
}

/// Run the subcommand.
pub fn run(a: &SweepArgs) -> Result<()> {
    run_with(a, Work::of(&a.shard))
}

/// Run the subcommand on `work`: the whole sweep, a shard of its paths
/// (start k / torques under torque k % torques), or a merge's paths.
pub fn run_with(a: &SweepArgs, work: Work<Item<Member>>) -> Result<()> {
    let setup = common::setup_traced(&a.chain, &a.solver, &a.obstacles)?;
    let spec = spec_of(a, &setup)?;
    let torques = spec.validate().map_err(|e| flag_error(e, &spec))?;
    let starts = if a.starts.is_none() && setup.explicit_start {
        1
    } else {
        spec.starts_deg.len()
    };
    spec.check_memory(setup.chain.reach(), torques.len() * starts)
        .map_err(|e| flag_error(e, &spec))?;
    common::check_outputs(a.json, &[("--output", a.output.as_ref())])?;
    // --starts comes before the start of --theta0/--omega0 or the file.
    let start = (a.starts.is_none() && setup.explicit_start).then_some(&setup.start);
    let solver = &setup.scenario.solver;
    let study = shard::study_of(&(&setup.chain, start, solver, &spec));

    let clock = Instant::now();
    let paths = torques.len() * starts;
    if let Work::Shard(s) = work {
        let output = shard::part_output(a.output.as_ref())?;
        let pb = common::progress_bar(s.items(paths).count() as u64, "tracing paths");
        let traced = || pb.inc(1);
        let items = sweep_part(&setup.chain, start, solver, &spec, s, &traced);
        pb.finish_and_clear();
        let items = items.context("tracing the paths")?;
        return shard::write("sweep", s, paths, study, items, output, a.json, clock);
    }
    let out = common::open(a.output.as_ref())?;
    let result = match work {
        Work::Merged {
            results,
            study: parts_study,
        } => {
            shard::check_study(&parts_study, &study)?;
            sweep_merged(&setup.chain, start, solver, &spec, results)
        }
        _ => {
            let pb = common::progress_bar(paths as u64, "tracing paths");
            let traced = || pb.inc(1);
            let result = run_sweep_with_progress(&setup.chain, start, solver, &spec, &traced);
            pb.finish_and_clear();
            result
        }
    };
    let result = result.context("tracing the paths")?;
    let wall = clock.elapsed().as_secs_f64();

    common::commit(out, |w| {
        hfm_io::tables::sweep::write_sweep(w, &result.members)
    })?;
    let incomplete = result.paths.iter().filter(|p| !p.completed).count();
    if incomplete > 0 {
        common::eprint(&format!(
            "warning: {incomplete} of {} paths did not complete their first cycle within \
             --max-duration {} s\n",
            result.paths.len(),
            num(spec.max_duration)
        ));
    }
    let report = render::report(a, &setup, &spec, &result, wall);
    if a.json {
        common::print_json(&report)
    } else {
        common::eprint(&render::human(&report));
        Ok(())
    }
}

//! `hfm workspace`: coverage of the ideal workspace by the reachable sets of
//! sets of start configurations (paper Fig. 4). The flags build the core's
//! [`hfm_core::analysis::CoverageSpec`], [`hfm_core::analysis::coverage_spec::run_coverage`] computes every figure, this module
//! renders them: a summary on stderr, JSON on stdout, the rasters as CSV.

use crate::args::{list, num, parse_list, ChainArgs, List, SolverArgs};
use crate::common::{self, FlagName, STARTS_HELP};
use crate::shard::{self, ShardArgs, Work};
use anyhow::{Context, Result};
use clap::Args;
use hfm_core::analysis::coverage_families::TracedFamily;
use hfm_core::analysis::coverage_spec::run_coverage_with_progress;
use hfm_core::analysis::coverage_spec::{coverage_items, coverage_merged, coverage_part};
use hfm_core::analysis::coverage_spec::{DEFAULT_POLAR_SIZE, DEFAULT_TORQUE_RANGE};
use hfm_core::analysis::path::DEFAULT_MAX_DURATION;
use hfm_core::analysis::shard::Item;
use hfm_core::analysis::{CoverageSpec, TorqueSpec};
use hfm_io::tables::raster::{write_polar_raster, write_raster};
use hfm_io::OutputTarget;
use std::time::Instant;

mod render;
mod segments;

/// Coverage of the ideal workspace by the reachable sets of start
/// configurations (paper Fig. 4).
///
/// The coverage of the ideal workspace (the disk of radius sum L_k) is
/// the area of the union of the reachable sets of the start configurations,
/// over the disk's area.
///
/// The reachable set of a start is the region swept by its first-cycle paths
/// for the torques given. For a continuous range (--torque-range) the region
/// between adjacent paths is filled and the torques are refined until
/// adjacent paths lie within --tolerance-cells cells; a range containing 0
/// also covers the band out to the rim (the tau -> 0 limit). For an explicit
/// list (--torques) only the region between adjacent listed paths is filled.
/// Among pegs (--obstacle) every start and sign is traced, a path may end at
/// rest against a peg, and a strip between adjacent paths is filled only
/// where they lie within --tolerance-cells of each other; the report adds the
/// coverage of the free area, the robust coverage (the filled strips alone:
/// reached by an interval of torques) and the discontinuities of the family.
/// By default the three start sets of the paper's Fig. 4 are reported
/// together: {0}, {0, 180} and {0, 90, 180, 270} deg.
#[derive(Debug, Clone, Args)]
#[command(
    after_help = "--starts may be repeated: each occurrence is one start set \
    (--starts 0 --starts 0,90,180,270). The rasters (--raster, --polar-raster) are \
    those of the LAST start set (by default the four-start set); polar angles are \
    measured from the -y axis, counter-clockwise, in deg. The scenario file gives the \
    chain, the start and the solver (and [run] max_duration); its [input] and other \
    [run] keys are not used.\n\
    Examples: hfm workspace --json; hfm workspace --starts 0 --grid 200 --raster cov.csv; \
    hfm workspace --torques -0.09,-0.02,0.02,0.09.\n\
    Exit codes: 0 ok, 1 run-time failure, 2 bad input, 3 infeasible."
)]
pub struct WorkspaceArgs {
    #[command(flatten)]
    pub chain: ChainArgs,

    #[arg(long, value_name = "DEG[,DEG..]", value_parser = parse_list, allow_hyphen_values = true,
          conflicts_with_all = ["theta0", "omega0"], help_heading = "Starts",
          help = format!("{STARTS_HELP}; one start set per occurrence [default: the sets of \
                          Fig. 4: {}, or the single start of --theta0/--omega0 or the scenario \
                          file's [start]]", fig4_sets()))]
    pub starts: Vec<List>,

    #[arg(long, value_name = "LO,HI", value_parser = parse_list, allow_hyphen_values = true,
          conflicts_with = "torques", help_heading = "Torques",
          help = format!("Continuous torque range, N m [default: {},{}, the paper's \
                          simulations]", num(DEFAULT_TORQUE_RANGE.0), num(DEFAULT_TORQUE_RANGE.1)))]
    pub torque_range: Option<List>,

    /// Only these torques, N m, comma-separated (non-zero): the region
    /// between adjacent listed paths is filled, nothing is refined
    #[arg(long, value_name = "T[,T..]", value_parser = parse_list, allow_hyphen_values = true,
          help_heading = "Torques")]
    pub torques: Option<List>,

    #[arg(long, value_name = "N", help_heading = "Accuracy",
          help = format!("Raster cells across the diameter of the disk [default: {}]",
                         CoverageSpec::default().grid))]
    pub grid: Option<usize>,

    #[arg(long, value_name = "X", allow_negative_numbers = true, help_heading = "Accuracy",
          help = format!("Refine a range until adjacent paths lie within X cells \
                          [default: {}]", num(CoverageSpec::default().tolerance_cells)))]
    pub tolerance_cells: Option<f64>,

    #[arg(long, value_name = "N", help_heading = "Accuracy",
          help = format!("Largest number of traced paths per family; beyond it the result \
                          is reported as not converged [default: {}]",
                         CoverageSpec::default().max_torques))]
    pub max_torques: Option<usize>,

    #[arg(long, value_name = "S", allow_negative_numbers = true, help_heading = "Accuracy",
          help = format!("Give up a first cycle after this simulated time, s [default: {}]",
                         num(DEFAULT_MAX_DURATION)))]
    pub max_duration: Option<f64>,

    /// Write the Cartesian raster of the last start set as CSV, cells inside
    /// the disk: i, j (column from the left, row from the bottom), x, y (cell
    /// centre, m), covered (0/1); `-` is stdout. With --shard: the part file
    /// (the merge writes the raster, to hfm merge -o)
    #[arg(
        long,
        short = 'o',
        visible_alias = "output",
        value_name = "FILE.csv",
        help_heading = "Output"
    )]
    pub raster: Option<OutputTarget>,

    /// Write the polar raster of the last start set as CSV: r (m), phi_deg
    /// (cell centre, from -y, counter-clockwise), covered (0/1); `-` is
    /// stdout. With --shard the merge writes it
    #[arg(long, value_name = "FILE.csv", help_heading = "Output")]
    pub polar_raster: Option<OutputTarget>,

    #[arg(long, value_name = "NR,NPHI", value_parser = parse_list, help_heading = "Output",
          help = format!("Cells of the polar raster: radii x angles [default: {},{}]",
                         DEFAULT_POLAR_SIZE.0, DEFAULT_POLAR_SIZE.1))]
    pub polar_size: Option<List>,

    /// Print the result as one JSON document on stdout (else a summary on
    /// stderr)
    #[arg(long, help_heading = "Output")]
    pub json: bool,

    #[command(flatten)]
    pub solver: SolverArgs,

    #[command(flatten)]
    pub obstacles: crate::args::ObstacleArgs,

    #[command(flatten)]
    pub plans: segments::SegmentArgs,

    #[command(flatten)]
    pub shard: ShardArgs,
}

/// The default start sets as the help shows them: `0; 0,180; ...`.
fn fig4_sets() -> String {
    let sets = CoverageSpec::default().start_sets_deg;
    sets.iter().map(|s| list(s)).collect::<Vec<_>>().join("; ")
}

/// The spec of the flags: a flag left out keeps the spec's default (the
/// scenario file's `[run] max_duration` comes before it).
fn spec_of(a: &WorkspaceArgs, setup: &common::Setup) -> Result<CoverageSpec> {
    let d = CoverageSpec::default();
    let torques = match (&a.torques, &a.torque_range) {
        (Some(List(v)), _) => TorqueSpec::List(v.clone()),
        (None, Some(r)) => {
            let (lo, hi) = common::pair(r, "--torque-range", "LO,HI")?;
            TorqueSpec::Range { lo, hi }
        }
        (None, None) => d.torques,
    };
    let polar_size = match &a.polar_size {
        None => d.polar_size,
        Some(v) => {
            let (nr, nphi) = common::pair(v, "--polar-size", "NR,NPHI")?;
            if nr.fract() != 0.0 || nphi.fract() != 0.0 || nr < 0.0 || nphi < 0.0 {
                return Err(crate::exit::usage(format!(
                    "--polar-size {}: needs two whole numbers of cells",
                    list(&v.0)
                )));
            }
            (nr as usize, nphi as usize)
        }
    };
    Ok(CoverageSpec {
        start_sets_deg: if a.starts.is_empty() {
            d.start_sets_deg
        } else {
            a.starts.iter().map(|l| l.0.clone()).collect()
        },
        torques,
        grid: a.grid.unwrap_or(d.grid),
        tolerance_cells: a.tolerance_cells.unwrap_or(d.tolerance_cells),
        max_torques: a.max_torques.unwrap_or(d.max_torques),
        max_duration: common::max_duration(setup, a.max_duration)?,
        polar_size,
    })
}

/// A bad field of the spec as a usage error naming its flag.
fn flag_error(e: hfm_core::Error, a: &WorkspaceArgs, spec: &CoverageSpec) -> anyhow::Error {
    let given = |v: &Option<List>| v.as_ref().map_or_else(String::new, |l| list(&l.0));
    let starts: Vec<String> = spec.start_sets_deg.iter().map(|s| list(s)).collect();
    common::spec_error(
        e,
        &[
            FlagName::list(
                "start_sets_deg",
                "--starts",
                starts.join(" --starts "),
                "deg",
            ),
            FlagName::list("torques", "--torques", given(&a.torques), "N m"),
            FlagName::list(
                "torque_range",
                "--torque-range",
                given(&a.torque_range),
                "N m",
            ),
            FlagName::list("polar_size", "--polar-size", given(&a.polar_size), "cells"),
        ],
    )
}

/// Run the subcommand.
pub fn run(a: &WorkspaceArgs) -> Result<()> {
    run_with(a, Work::of(&a.shard))
}

/// Run the subcommand on `work`: the whole map, a shard of its families (a
/// start and a torque sign each; one family when every start is a rotation
/// of the first and the torques are symmetric), or a merge's families.
pub fn run_with(a: &WorkspaceArgs, work: Work<Item<TracedFamily>>) -> Result<()> {
    let setup = common::setup_traced(&a.chain, &a.solver, &a.obstacles)?;
    let spec = spec_of(a, &setup)?;
    spec.validate().map_err(|e| flag_error(e, a, &spec))?;
    let shape = a.plans.shape()?;
    if shape.is_some() && setup.chain.axial().is_some() {
        return Err(crate::exit::usage(
            "--segments with --axial-stiffness: torque plans run on rigid links only",
        ));
    }
    // --starts comes before the start of --theta0/--omega0 or the file.
    let start = (a.starts.is_empty() && setup.explicit_start).then_some(&setup.start);
    let solver = &setup.scenario.solver;
    if !matches!(work, Work::Whole) && shape.is_some() {
        return Err(crate::exit::usage(
            "--shard with --segments: the maps of torque plans are not split into shards; \
             run them whole",
        ));
    }
    let clock = Instant::now();
    let study = shard::study_of(&(&setup.chain, start, solver, &spec));
    if let Work::Shard(s) = work {
        let output = shard::part_output(a.raster.as_ref())?;
        common::check_outputs(a.json, &[("--output", Some(output))])?;
        let pb = common::spinner("tracing the families");
        let count = std::sync::atomic::AtomicUsize::new(0);
        let traced = || {
            let k = count.fetch_add(1, std::sync::atomic::Ordering::Relaxed) + 1;
            pb.set_message(format!("tracing the families: {k} paths traced"));
        };
        let items = coverage_part(&setup.chain, start, solver, &spec, s, &traced);
        pb.finish_and_clear();
        let items = items.context("computing the coverage")?;
        let total = coverage_items(&setup.chain, start, &spec)?;
        return shard::write("workspace", s, total, study, items, output, a.json, clock);
    }
    common::check_outputs(
        a.json,
        &[
            ("--raster", a.raster.as_ref()),
            ("--polar-raster", a.polar_raster.as_ref()),
        ],
    )?;
    let raster_out = common::open(a.raster.as_ref())?;
    let polar_out = common::open(a.polar_raster.as_ref())?;
    let what = format!(
        "computing the reachable sets on a {} x {} grid",
        spec.grid, spec.grid
    );
    let pb = common::spinner(&what);
    // The refinement decides the number of paths: a count, not a bar.
    let count = std::sync::atomic::AtomicUsize::new(0);
    let traced = || {
        let k = count.fetch_add(1, std::sync::atomic::Ordering::Relaxed) + 1;
        pb.set_message(format!("{what}: {k} paths traced"));
    };
    if let Some(shape) = &shape {
        let map = segments::run(a, &setup, &spec, shape, start, &traced);
        pb.finish_and_clear();
        let (map, wall) = map?;
        common::commit(raster_out, |w| write_raster(w, &map.raster))?;
        common::commit(polar_out, |w| {
            write_polar_raster(w, &map.raster, spec.polar_size)
        })?;
        return segments::render(a, &setup, &spec, &map, wall);
    }
    let cov = match work {
        Work::Merged {
            results,
            study: parts_study,
        } => {
            shard::check_study(&parts_study, &study)?;
            coverage_merged(&setup.chain, start, solver, &spec, results)
        }
        _ => run_coverage_with_progress(&setup.chain, start, solver, &spec, &traced),
    };
    pb.finish_and_clear();
    let cov = cov.context("computing the coverage")?;
    let wall = clock.elapsed().as_secs_f64();

    common::commit(raster_out, |w| write_raster(w, &cov.raster))?;
    common::commit(polar_out, |w| {
        write_polar_raster(w, &cov.raster, spec.polar_size)
    })?;
    let report = render::report(a, &setup, &spec, &cov, wall);
    if !cov.converged {
        common::eprint(&format!(
            "warning: the torque refinement stopped at --max-torques {} before adjacent paths \
             were within {} cells: the coverage is a lower bound\n",
            spec.max_torques,
            num(spec.tolerance_cells)
        ));
    }
    if a.json {
        common::print_json(&report)
    } else {
        common::eprint(&render::human(&report));
        Ok(())
    }
}

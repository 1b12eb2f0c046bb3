//! `hfm workspace`: coverage of the ideal workspace by the reachable sets of
//! sets of start configurations (paper Fig. 4). The flags build the core's
//! [`hfm_core::analysis::CoverageSpec`], [`hfm_core::analysis::coverage_spec::run_coverage`] computes every figure, this module
//! renders them: a summary on stderr, JSON on stdout, the rasters as CSV.

use crate::args::{list, num, List};
use crate::common::{self, FlagName};
use crate::shard::{self, Work};
use anyhow::{Context, Result};
use hfm_core::analysis::coverage_families::TracedFamily;
use hfm_core::analysis::coverage_spec::run_coverage_with_progress;
use hfm_core::analysis::coverage_spec::{coverage_items, coverage_merged, coverage_part};
use hfm_core::analysis::shard::Item;
use hfm_core::analysis::{CoverageSpec, TorqueSpec};
use hfm_io::tables::raster::{write_polar_raster, write_raster};
use std::time::Instant;

mod args;
mod render;
mod segments;

pub use args::WorkspaceArgs;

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

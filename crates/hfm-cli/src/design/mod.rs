//! `hfm design`: a design study over a grid of chains (hfm_study::design).
//! The flags build the grid ([`args`]), the designs are evaluated (whole, a
//! shard of them, or a merge's parts), [`render`] draws the Pareto front and
//! the summary.

mod args;
mod render;

pub use args::DesignArgs;

use crate::common;
use crate::shard::{self, Work};
use anyhow::{Context, Result};
use args::grid_of;
use hfm_core::analysis::shard::Item;
use hfm_io::OutputTarget;
use hfm_study::design::{
    design_merged, design_part, DesignGrid, DesignRow, DesignStudy, DESIGN_COLUMNS,
};
use serde::Serialize;
use std::time::Instant;

#[derive(Debug, Serialize)]
struct Report<'a> {
    version: &'static str,
    command: &'static str,
    grid: &'a DesignGrid,
    designs: usize,
    /// The Pareto front, largest coverage first.
    front: Vec<&'a DesignRow>,
    rows: &'a [DesignRow],
    output: Option<String>,
    threads: usize,
    wall_time: f64,
}

/// Run the subcommand.
pub fn run(a: &DesignArgs) -> Result<()> {
    run_with(a, Work::of(&a.shard))
}

/// Run the subcommand on `work`: the whole study, a shard of its designs,
/// or the designs of a merge's parts.
pub fn run_with(a: &DesignArgs, work: Work<Item<DesignRow>>) -> Result<()> {
    let grid = grid_of(a)?;
    let figure = (a.figure.as_ref())
        .map(|p| {
            let format = hfm_plot::Format::from_path(p)
                .map_err(|e| crate::exit::UsageError(format!("--figure {}: {e}", p.display())))?;
            Ok::<_, anyhow::Error>((OutputTarget::File(p.clone()), format))
        })
        .transpose()?;
    let figure_target = figure.as_ref().map(|(t, _)| t);
    common::check_outputs(
        a.json,
        &[("--output", a.output.as_ref()), ("--figure", figure_target)],
    )?;
    let study = shard::study_of(&grid);
    let designs = grid.designs().len();
    let clock = Instant::now();
    let threads = rayon::current_num_threads();
    let evaluate = |s| {
        let n = hfm_core::analysis::Shard::items(&s, designs).count();
        let pb = common::progress_bar(n as u64, "evaluating designs");
        let done = || pb.inc(1);
        let items = design_part(&grid, s, &done);
        pb.finish_and_clear();
        items.context("evaluating the designs")
    };
    if let Work::Shard(s) = work {
        let output = shard::part_output(a.output.as_ref())?;
        if a.figure.is_some() {
            return Err(crate::exit::UsageError(
                "--figure draws the whole study: give it to hfm merge, not to a shard".into(),
            )
            .into());
        }
        let items = evaluate(s)?;
        return shard::write("design", s, designs, study, items, output, a.json, clock);
    }
    let out = common::open(a.output.as_ref())?;
    let fig_out = common::open(figure_target)?;
    let items = match work {
        Work::Merged {
            results,
            study: parts_study,
        } => {
            shard::check_study(&parts_study, &study)?;
            results
        }
        _ => evaluate(hfm_core::analysis::Shard::WHOLE)?,
    };
    let result: DesignStudy = design_merged(&grid, items)?;
    let records: Vec<serde_json::Value> = (result.records().iter())
        .map(|r| serde_json::to_value(r).expect("a row serializes"))
        .collect();
    common::commit_table(out, DESIGN_COLUMNS, &records)?;
    if let Some((_, format)) = figure {
        let bytes = render::pareto(&result, format)?;
        common::commit(fig_out, |w| std::io::Write::write_all(w, &bytes))?;
    }
    let report = Report {
        version: common::VERSION,
        command: "design",
        grid: &grid,
        designs,
        front: result.front.iter().map(|&i| &result.rows[i]).collect(),
        rows: &result.rows,
        output: a.output.as_ref().map(ToString::to_string),
        threads,
        wall_time: clock.elapsed().as_secs_f64(),
    };
    if a.json {
        common::print_json(&report)
    } else {
        common::eprint(&render::human(&report));
        Ok(())
    }
}

//! `hfm reach` with a batch of targets (`--target` repeated or `--targets
//! FILE.csv`): every target searched as one target is
//! ([`hfm_core::analysis::reach_batch`]), a table on stderr, one JSON
//! document with an answer per target, and the table as CSV (`-o`).

use super::render::{Answer, Parameters};
use crate::common::{self, Start};
use crate::exit::Infeasible;
use crate::shard::{self, Work};
use anyhow::{Context, Result};
use hfm_core::analysis::reach::{ReachRun, ReachSpec};
use hfm_core::analysis::reach_batch::{reach_batch, reach_batch_merged, TargetRow, TARGET_COLUMNS};
use hfm_core::analysis::shard::Item;
use serde::Serialize;
use std::time::Instant;

/// The JSON document of a batch.
#[derive(Debug, Serialize)]
struct BatchReport {
    version: &'static str,
    command: &'static str,
    /// Targets in the batch.
    count: usize,
    /// Targets reached.
    reached: usize,
    targets: Vec<Answer>,
    parameters: Parameters,
    output: Option<String>,
    wall_time: f64,
}

/// Search every target of `points` (or take the merge's answers), write
/// the table to `--output`, report.
pub(super) fn run(
    a: &super::ReachArgs,
    setup: &common::Setup,
    starts: &[Start],
    spec: &ReachSpec,
    points: &[[f64; 2]],
    work: Work<Item<ReachRun>>,
) -> Result<()> {
    common::check_outputs(a.json, &[("--output", a.output.as_ref())])?;
    let out = common::open(a.output.as_ref())?;
    let states: Vec<_> = starts.iter().map(|s| s.state.clone()).collect();
    let clock = Instant::now();
    let runs = match work {
        Work::Merged { results, study } => {
            shard::check_study(&study, &super::inputs::study(setup, &states, spec, points))?;
            reach_batch_merged(points.len(), results)
        }
        _ => {
            let pb = common::progress_bar(points.len() as u64, "reaching targets");
            let done = || pb.inc(1);
            let runs = reach_batch(&setup.chain, &states, spec, points, &done);
            pb.finish_and_clear();
            runs
        }
    };
    let runs = runs.context("searching the torques")?;
    let rows: Vec<serde_json::Value> = (points.iter().zip(&runs).enumerate())
        .map(|(i, (p, r))| serde_json::to_value(TargetRow::of(i, *p, r)))
        .collect::<std::result::Result<_, _>>()?;
    common::commit_table(out, &TARGET_COLUMNS, &rows)?;
    let targets: Vec<Answer> = (points.iter().zip(&runs))
        .map(|(p, r)| Answer::of(*p, r))
        .collect();
    let reached = targets.iter().filter(|t| t.reachable).count();
    let report = BatchReport {
        version: common::VERSION,
        command: "reach",
        count: points.len(),
        reached,
        targets,
        parameters: super::inputs::parameters(setup, starts, spec),
        output: a.output.as_ref().map(ToString::to_string),
        wall_time: clock.elapsed().as_secs_f64(),
    };
    if a.json {
        common::print_json(&report)?;
    } else {
        common::eprint(&human(&report));
    }
    if reached == 0 {
        return Err(Infeasible(format!(
            "none of the {} targets is reachable with torques in [{}, {}] N m",
            points.len(),
            spec.options.torque_range.0,
            spec.options.torque_range.1
        ))
        .into());
    }
    Ok(())
}

/// The table: one line per target.
fn human(r: &BatchReport) -> String {
    let mut out = format!(
        "{} of {} targets reachable ({}), in {:.2} s\n",
        r.reached, r.count, r.parameters.prefer, r.wall_time
    );
    out.push_str(&format!(
        "  {:>5} {:>10} {:>10} {:>5} {:>14} {:>10} {:>11}\n",
        "#", "x m", "y m", "start", "torque N m", "time s", "miss m"
    ));
    for (i, t) in r.targets.iter().enumerate() {
        let (x, y) = (t.target.x, t.target.y);
        match (&t.chosen, &t.unreachable) {
            (Some(c), _) => out.push_str(&format!(
                "  {i:>5} {x:>10.5} {y:>10.5} {:>5} {:>14.8} {:>10.5} {:>11.3e}\n",
                c.start, c.torque, c.time, c.radial_miss
            )),
            (None, u) => {
                let nearest = u.as_ref().and_then(|u| u.nearest.as_ref());
                let near = nearest.map_or_else(String::new, |n| {
                    format!(" (nearest point {:.4} m away)", n.distance)
                });
                out.push_str(&format!("  {i:>5} {x:>10.5} {y:>10.5} unreachable{near}\n"));
            }
        }
    }
    if let Some(o) = &r.output {
        out.push_str(&format!("table written to {o}\n"));
    }
    out
}

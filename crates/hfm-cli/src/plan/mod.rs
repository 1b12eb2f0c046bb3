//! `hfm plan`: a torque that switches once (two constant segments on the
//! 250 Hz control grid) whose TCP path passes through a target, also one
//! that no constant torque reaches. Flags ([`args`]) ->
//! [`hfm_core::analysis::plan::PlanOptions`] -> one call of [`run_plan_study`]
//! (the search, the chosen plan re-simulated, its Monte Carlo) -> JSON / a
//! plan file (hfm-io) / a summary ([`render`]).

mod args;
mod render;

pub use args::PlanArgs;

use crate::args::num;
use crate::common::{self, ModelJson};
use crate::exit::{usage, Infeasible};
use anyhow::Result;
use args::dflt;
use hfm_core::analysis::plan::Objective;
use hfm_core::control::plan::{run_plan_study, PlanMonteCarloSpec, PlanStudy};
use hfm_io::plan::{describe, plan_to_toml};
use serde::Serialize;
use std::io::Write;
use std::time::Instant;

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
                common::eprint(&render::human(
                    &study,
                    best,
                    miss,
                    &o,
                    [x, y],
                    clock.elapsed().as_secs_f64(),
                ));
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

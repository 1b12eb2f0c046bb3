//! `hfm control --plan FILE.toml --target X,Y`: a torque plan as the
//! feed-forward, closed loop (the radial PID tracking the plan's nominal
//! path in time) beside open loop on the same perturbed plant and noise
//! ([`hfm_core::control::plan::plan_pair`]).

use super::{ControlArgs, PlantJson};
use crate::args::num;
use crate::common::{self, ModelJson};
use crate::control_args::Mapped;
use crate::control_json::{FeedForwardJson, LoopJson, PidJson, StartJson, UncertaintyJson};
use crate::exit::UsageError;
use anyhow::{Context, Result};
use hfm_core::control::plan::{plan_pair, PairFigures, PlanMonteCarloSpec};
use hfm_io::tables::control_log::write_ticks;
use serde::Serialize;
use std::path::Path;
use std::time::Instant;

/// An output as [`common::open`] opens it.
type Opened = (hfm_io::OutputTarget, hfm_io::Output);

#[derive(Debug, Clone, Serialize)]
struct Parameters {
    #[serde(flatten)]
    model: ModelJson,
    start: StartJson,
    plan: String,
    feed_forward: FeedForwardJson,
    target: [f64; 2],
    pid: PidJson,
    engage_time: f64,
    margin: f64,
    #[serde(rename = "loop")]
    loop_: LoopJson,
    uncertainty: UncertaintyJson,
    plant: PlantJson,
}

#[derive(Debug, Clone, Serialize)]
struct Report {
    version: &'static str,
    command: &'static str,
    parameters: Parameters,
    #[serde(flatten)]
    figures: PairFigures,
    output: Option<String>,
    open_output: Option<String>,
    wall_time: f64,
}

/// Run `hfm control --plan`; `outputs` are `-o` and `--open-output`, opened
/// (checked) by the caller as for every control run.
pub fn run(
    a: &ControlArgs,
    plan_file: &Path,
    setup: &common::Setup,
    m: &Mapped,
    (out, open_out): (Option<Opened>, Option<Opened>),
) -> Result<()> {
    let s = &m.spec;
    let Some(target) = s.target() else {
        return Err(UsageError("--plan: give the plan's target with --target X,Y".into()).into());
    };
    let plan = hfm_io::plan::load_plan(plan_file).context("--plan")?;
    let lo = &s.loop_options;
    plan.validate((-lo.tau_max, lo.tau_max)).map_err(|e| {
        UsageError(format!(
            "--plan {}: {e} (--tau-max {})",
            plan_file.display(),
            num(lo.tau_max)
        ))
    })?;
    let spec = PlanMonteCarloSpec::of_control(s);
    let clock = Instant::now();
    let pb = common::spinner("playing the plan closed and open loop");
    let pair = plan_pair(&setup.chain, &setup.start, &plan, target, &spec);
    pb.finish_and_clear();
    let pair = pair.map_err(|e| m.error(e, "the plan run failed"))?;
    let wall = clock.elapsed().as_secs_f64();
    common::commit(out, |w| write_ticks(w, &pair.closed.record.ticks, None))?;
    common::commit(open_out, |w| write_ticks(w, &pair.open.record.ticks, None))?;
    let report = Report {
        version: common::VERSION,
        command: "control",
        parameters: Parameters {
            model: ModelJson::of(&setup.scenario),
            start: StartJson::of(&setup.start),
            plan: hfm_io::plan::describe(&plan),
            feed_forward: FeedForwardJson::of_plan(&plan),
            target,
            pid: PidJson::of(s, m.preset),
            engage_time: spec.engage_time,
            margin: spec.margin,
            loop_: LoopJson::of(&spec.loop_options),
            uncertainty: UncertaintyJson::of(&s.uncertainty, s.seed),
            plant: PlantJson {
                masses: pair.plant.masses().to_vec(),
                damping: pair.plant.damping().to_vec(),
            },
        },
        figures: pair.figures(),
        output: a.output.as_ref().map(ToString::to_string),
        open_output: a.open_output.as_ref().map(ToString::to_string),
        wall_time: wall,
    };
    if a.json {
        return common::print_json(&report);
    }
    common::eprint(&format!(
        "plan {} through ({}, {}) m: nominal passage at {:.4} s ({:.3e} m)\n  closed loop \
         (radial PID tracking the plan's path): miss {:.3} mm at ({:.4}, {:.4}) m\n  open loop \
         (the plan alone):                     miss {:.3} mm at ({:.4}, {:.4}) m\n  plant: \
         masses {:?} kg, damping {:?} N m s/rad ({:.2} s)\n",
        report.parameters.plan,
        num(target[0]),
        num(target[1]),
        pair.passage_time,
        pair.nominal_distance,
        1e3 * pair.closed.distance,
        pair.closed.point[0],
        pair.closed.point[1],
        1e3 * pair.open.distance,
        pair.open.point[0],
        pair.open.point[1],
        report.parameters.plant.masses,
        report.parameters.plant.damping,
        wall
    ));
    Ok(())
}

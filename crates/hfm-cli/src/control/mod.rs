//! `hfm control`: one closed-loop run of the paper's radial PID beside the
//! open loop on the same perturbed plant and noise (paper Sec. IV, VI, Fig. 8).

mod plan;
mod render;

use crate::args::{num, ChainArgs, SolverArgs};
use crate::common::{self, ModelJson};
use crate::control_args::{self, uncertainty_args, ControllerArgs};
use crate::control_json::{
    FeedForwardJson, LoopJson, PidJson, StartJson, UncertaintyJson, WatchJson,
};
use anyhow::Result;
use clap::Args;
use hfm_core::control::results::{run_control, ControlRun, LoopFigures};
use hfm_io::tables::control_log::write_ticks;
use hfm_io::OutputTarget;
use serde::Serialize;
use std::time::Instant;

uncertainty_args!(
    /// Parameter error and noise of `control` (none by default).
    ControlUncertaintyArgs,
    hfm_core::control::spec::ControlSpec::default().uncertainty
);

/// Run the paper's radial PID once, beside the open loop, on the same
/// perturbed plant with the same noise.
///
/// The controller measures the TCP at --rate, compares its radius with the
/// desired path's (the nominal first-cycle path of --desired-torque) at the
/// measured polar angle, and adds sign(tau0) (Kp e + Ki int e + Kd de/dt) to
/// the feed-forward torque tau0 (e = r - r_desired, m). The loop engages at
/// --engage-deg and holds its last command past --hold-deg. The open loop
/// applies tau0 throughout. Reported for both: the convergence angle, the RMS
/// error after it, the radial error at the watched angle (the target's, or
/// --watch-deg), the miss distance to the target, the final torque. Units are
/// SI (m, s, N m, rad) except where a flag or a field says deg.
#[derive(Debug, Clone, Args)]
#[command(
    after_help = "The CSV (--output, --open-output) has one row per control tick: \
    t (s), x, y, r (m, the plant's true TCP), phi (rad, its polar angle swept since \
    the start), r_desired (m, the desired radius at the measured angle), error (m, \
    measured r - r_desired as the PID sees it), tau (N m, the command). r_desired \
    and error are empty where the PID is not engaged; past the hold angle error is \
    empty. For the open loop they are what the PID would have seen. The plant's \
    masses and damping are the nominal ones scaled by 1 + U(-E, E) (--param-error), \
    drawn from --seed; the open loop runs on the same plant and noise. The paper's \
    Fig. 8 scenario (b): --torque 0.04 --desired-torque 0.06 (error at 150 deg). The \
    scenario file gives the chain, the start and the solver (and [run] \
    max_duration); its [input] and other [run] keys are not used.\n\
    Examples: hfm control --torque 0.04 --desired-torque 0.06 --noise 0.02 \
    --param-error 0.05; hfm control --target 0.1,0 --json -o closed.csv.\n\
    Exit codes: 0 ok, 1 run-time failure, 2 bad input, 3 the target is not reachable."
)]
pub struct ControlArgs {
    #[command(flatten)]
    pub chain: ChainArgs,

    #[command(flatten)]
    pub controller: ControllerArgs,

    #[command(flatten)]
    pub uncertainty: ControlUncertaintyArgs,

    /// Write the closed loop's ticks as CSV to this file (replaced only when
    /// the run succeeds); `-` is stdout. Without it no CSV is written
    #[arg(long, short, value_name = "FILE.csv", help_heading = "Output")]
    pub output: Option<OutputTarget>,

    /// Write the open loop's ticks as CSV (the same columns) to this file;
    /// `-` is stdout
    #[arg(long, value_name = "FILE.csv", help_heading = "Output")]
    pub open_output: Option<OutputTarget>,

    /// Print the summary as one JSON document on stdout (else a table on
    /// stderr)
    #[arg(long, help_heading = "Output")]
    pub json: bool,

    #[command(flatten)]
    pub solver: SolverArgs,

    #[command(flatten)]
    pub obstacles: crate::args::ObstacleArgs,

    /// Play this torque plan (the TOML of `hfm plan -o`) as the
    /// feed-forward through --target: closed loop (the radial PID tracking
    /// the plan's nominal path in time) beside open loop (the plan alone),
    /// on the same perturbed plant and noise; each run until the nominal
    /// passage plus 50 ms, measured by its nearest approach to the target
    #[arg(long, value_name = "FILE.toml", requires = "target",
          conflicts_with_all = ["torque", "desired_torque"], help_heading = "Plan")]
    pub plan: Option<std::path::PathBuf>,
}

#[derive(Debug, Clone, Serialize)]
pub(super) struct PlantJson {
    /// kg.
    masses: Vec<f64>,
    /// N m s/rad.
    damping: Vec<f64>,
}

#[derive(Debug, Clone, Serialize)]
struct Parameters {
    #[serde(flatten)]
    model: ModelJson,
    start: StartJson,
    feed_forward: FeedForwardJson,
    desired_torque: f64,
    pid: PidJson,
    #[serde(rename = "loop")]
    loop_: LoopJson,
    uncertainty: UncertaintyJson,
    watch: WatchJson,
    plant: PlantJson,
}

#[derive(Debug, Clone, Serialize)]
struct Report {
    version: &'static str,
    command: &'static str,
    parameters: Parameters,
    closed: LoopFigures,
    open: LoopFigures,
    /// |open error at watch| / |closed error at watch|.
    error_ratio_open_closed: Option<f64>,
    output: Option<String>,
    open_output: Option<String>,
    wall_time: f64,
}

/// Run the subcommand.
pub fn run(a: &ControlArgs) -> Result<()> {
    let setup = common::setup_among(&a.chain, &a.solver, &a.obstacles)?;
    let mut m = control_args::map(&a.controller, &setup)?;
    a.uncertainty.apply(&mut m);
    m.validate()?;
    common::check_outputs(
        a.json,
        &[
            ("--output", a.output.as_ref()),
            ("--open-output", a.open_output.as_ref()),
        ],
    )?;
    let out = common::open(a.output.as_ref())?;
    let open_out = common::open(a.open_output.as_ref())?;
    if let Some(p) = &a.plan {
        return plan::run(a, p, &setup, &m, (out, open_out));
    }

    let clock = Instant::now();
    let pb = common::spinner(match m.spec.target() {
        Some(_) => "searching the torque for the target, then running the closed and the open loop",
        None => "running the closed and the open loop",
    });
    let run = run_control(&setup.chain, &setup.start, &m.spec);
    pb.finish_and_clear();
    let run = run
        .map_err(|e| m.error(e, "the control run failed"))?
        .map_err(|u| control_args::unreachable(&m.spec, u))?;
    let wall = clock.elapsed().as_secs_f64();
    let o = &run.outcome;
    common::commit(out, |w| write_ticks(w, &o.closed_record.ticks, None))?;
    common::commit(open_out, |w| {
        write_ticks(w, &o.open_record.ticks, Some(&o.pid))
    })?;

    let report = report(a, &setup, &m, &run, wall);
    for (name, sum) in [("closed", &report.closed), ("open", &report.open)] {
        if sum.completed == Some(false) {
            common::eprint(&format!(
                "warning: the {name} loop did not complete its first cycle within \
                 --max-duration {} s\n",
                num(m.spec.loop_options.duration)
            ));
        }
    }
    if a.json {
        common::print_json(&report)
    } else {
        common::eprint(&render::human(&report));
        Ok(())
    }
}

fn report(
    a: &ControlArgs,
    setup: &common::Setup,
    m: &control_args::Mapped,
    run: &ControlRun,
    wall: f64,
) -> Report {
    let (s, o, p) = (&m.spec, &run.outcome, &run.prepared);
    Report {
        version: common::VERSION,
        command: "control",
        parameters: Parameters {
            model: ModelJson::of(&setup.scenario),
            start: StartJson::of(&setup.start),
            feed_forward: FeedForwardJson::of(s, p),
            desired_torque: p.desired,
            pid: PidJson::of(s, m.preset),
            loop_: LoopJson::of(&s.loop_options),
            uncertainty: UncertaintyJson::of(&s.uncertainty, s.seed),
            watch: WatchJson::of(s, p.watch),
            plant: PlantJson {
                masses: o.plant.masses().to_vec(),
                damping: o.plant.damping().to_vec(),
            },
        },
        closed: run.closed.clone(),
        open: run.open.clone(),
        error_ratio_open_closed: run.error_ratio_open_closed,
        output: a.output.as_ref().map(ToString::to_string),
        open_output: a.open_output.as_ref().map(ToString::to_string),
        wall_time: wall,
    }
}

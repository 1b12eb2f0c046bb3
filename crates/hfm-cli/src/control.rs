//! `hfm control`: one closed-loop run of the paper's radial PID beside the
//! open loop on the same perturbed plant and noise (paper Sec. IV, VI, Fig. 8).

use crate::args::{list, num, ChainArgs, SolverArgs};
use crate::common::{self, ModelJson};
use crate::controller::{
    self, uncertainty_args, ControllerArgs, FeedForwardJson, LoopJson, PidJson, UncertaintyJson,
    WatchJson,
};
use anyhow::{Context, Result};
use clap::Args;
use hfm_core::control::noise::Uncertainty;
use hfm_core::control::results::{control_prepared, ControlRun, LoopFigures};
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
}

#[derive(Debug, Clone, Serialize)]
struct StartJson {
    theta0: Vec<f64>,
    omega0: Vec<f64>,
}

#[derive(Debug, Clone, Serialize)]
struct PlantJson {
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
    let setup = common::setup(&a.chain, &a.solver)?;
    let s = controller::settings(&a.controller, &setup)?;
    let uncertainty: Uncertainty = a.uncertainty.resolve()?;
    common::check_outputs(
        a.json,
        &[
            ("--output", a.output.as_ref()),
            ("--open-output", a.open_output.as_ref()),
        ],
    )?;
    let out = common::open(a.output.as_ref())?;
    let open_out = common::open(a.open_output.as_ref())?;

    let clock = Instant::now();
    let spec = s.spec(uncertainty, &setup)?;
    let (ff, prepared) = controller::prepare(&spec, &setup)?;
    let pb = common::spinner("running the closed and the open loop");
    let run = control_prepared(&setup.chain, &setup.start, &spec, prepared);
    pb.finish_and_clear();
    let run = run.context("the control run failed")?;
    let wall = clock.elapsed().as_secs_f64();
    let outcome = &run.outcome;

    common::commit(out, |w| {
        hfm_io::tables::control_log::write_ticks(w, &outcome.closed_record.ticks, None)
    })?;
    common::commit(open_out, |w| {
        hfm_io::tables::control_log::write_ticks(w, &outcome.open_record.ticks, Some(&outcome.pid))
    })?;

    let report = report(a, &setup, &s, ff, &uncertainty, &run, wall);
    for (name, sum) in [("closed", &report.closed), ("open", &report.open)] {
        if sum.completed == Some(false) {
            common::eprint(&format!(
                "warning: the {name} loop did not complete its first cycle within \
                 --max-duration {} s\n",
                num(s.loop_options.duration)
            ));
        }
    }
    if a.json {
        common::print_json(&report)
    } else {
        common::eprint(&human(&report));
        Ok(())
    }
}

fn report(
    a: &ControlArgs,
    setup: &common::Setup,
    s: &controller::Settings,
    ff: FeedForwardJson,
    u: &Uncertainty,
    run: &ControlRun,
    wall: f64,
) -> Report {
    let (o, desired, watch) = (&run.outcome, run.prepared.desired, run.prepared.watch);
    Report {
        version: common::VERSION,
        command: "control",
        parameters: Parameters {
            model: ModelJson::of(&setup.scenario),
            start: StartJson {
                theta0: setup.start.theta.clone(),
                omega0: setup.start.omega.clone(),
            },
            feed_forward: ff,
            desired_torque: desired,
            pid: s.pid_json(),
            loop_: s.loop_json(),
            uncertainty: controller::uncertainty_json(u, s.seed),
            watch: controller::watch_json(s, watch),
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

fn human(r: &Report) -> String {
    let p = &r.parameters;
    let u = &p.uncertainty;
    let lo = &p.loop_;
    let ff = match &p.feed_forward.reach {
        Some(reach) => format!(
            "{} N m (reach: arrives at {:.1} deg after {:.4} s)",
            common::short(p.feed_forward.torque),
            reach.phi_deg,
            reach.time
        ),
        None => format!("{} N m", common::short(p.feed_forward.torque)),
    };
    let mut out = format!(
        "closed vs open loop: tau0 = {ff}, desired path of {} N m\n\
         PID Kp {} N m/m, Ki {} N m/(m s), Kd {} N m s/m, engaged {}..{} deg; {} Hz, {}{}, \
         delay {} ticks, |tau| <= {} N m\n\
         uncertainty: param error {} %, torque noise {} %, measurement noise {} %, \
         mocap noise {} m, seed {}\n\
         plant: masses [{}] kg, damping [{}] N m s/rad\n",
        common::short(p.desired_torque),
        num(p.pid.kp),
        num(p.pid.ki),
        num(p.pid.kd),
        common::short(p.pid.engage_deg),
        common::short(p.pid.hold_deg),
        num(lo.rate),
        lo.actuation,
        lo.pulse_width
            .map_or(String::new(), |w| format!(" ({} s pulses)", num(w))),
        lo.delay_ticks,
        num(lo.tau_max),
        common::short(100.0 * u.param_error),
        common::short(100.0 * u.torque_noise),
        common::short(100.0 * u.measurement_noise),
        num(u.mocap_noise),
        u.seed,
        p.plant
            .masses
            .iter()
            .map(|&m| common::short(m))
            .collect::<Vec<_>>()
            .join(", "),
        p.plant
            .damping
            .iter()
            .map(|&b| common::short(b))
            .collect::<Vec<_>>()
            .join(", "),
    );
    let watch = match p.watch.target {
        Some(t) => format!("error at the target ({}) mm", list(&t)),
        None => format!("error at {} deg mm", common::short(p.watch.angle_deg)),
    };
    let f = |v: Option<f64>, unit_scale: f64, prec: usize| {
        v.map_or_else(|| "-".into(), |x| format!("{:.*}", prec, x * unit_scale))
    };
    let rows: Vec<(String, String, String)> = vec![
        (
            "convergence angle deg".into(),
            f(r.closed.convergence_angle_deg, 1.0, 1),
            f(r.open.convergence_angle_deg, 1.0, 1),
        ),
        (
            "RMS error after it mm".into(),
            f(r.closed.rms_after_convergence, 1e3, 3),
            f(r.open.rms_after_convergence, 1e3, 3),
        ),
        (
            watch,
            f(r.closed.error_at_watch, 1e3, 3),
            f(r.open.error_at_watch, 1e3, 3),
        ),
        (
            "miss distance mm".into(),
            f(r.closed.miss_distance, 1e3, 3),
            f(r.open.miss_distance, 1e3, 3),
        ),
        (
            "final torque N m".into(),
            common::short(r.closed.final_torque),
            common::short(r.open.final_torque),
        ),
        (
            "first cycle completed".into(),
            yes(r.closed.completed),
            yes(r.open.completed),
        ),
        (
            "ticks".into(),
            r.closed.ticks.to_string(),
            r.open.ticks.to_string(),
        ),
    ];
    let width = rows.iter().map(|r| r.0.len()).max().unwrap_or(0);
    out.push_str(&format!(
        "  {:<width$} {:>12} {:>12}\n",
        "", "closed", "open"
    ));
    for (name, c, o) in rows {
        if p.watch.target.is_none() && name.starts_with("miss") {
            continue;
        }
        out.push_str(&format!("  {name:<width$} {c:>12} {o:>12}\n"));
    }
    if let Some(q) = r.error_ratio_open_closed {
        out.push_str(&format!(
            "|error| at the watched angle, open / closed: {q:.2}\n"
        ));
    }
    for (what, o) in [("closed", &r.output), ("open", &r.open_output)] {
        if let Some(o) = o {
            out.push_str(&format!("{what}-loop ticks written to {o}\n"));
        }
    }
    out.push_str(&format!("wall time {:.3} s\n", r.wall_time));
    out
}

fn yes(b: Option<bool>) -> String {
    match b {
        Some(true) => "yes",
        Some(false) => "NO",
        None => "-",
    }
    .into()
}

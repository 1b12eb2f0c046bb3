//! `hfm rig run`: the host loop on a board (real or `hfm rig virtual`).

use super::log_file::LogFile;
use super::report::{human, timing, Parameters, Report};
use super::run_args::{calibration, check_line, reject_simulation_flags, RunArgs};
use super::stop::stop_flag;
use super::{secs, udp_addr};
use crate::args::num;
use crate::common::{self, ModelJson};
use crate::control_args;
use crate::control_json::{FeedForwardJson, LoopJson, PidJson};
use crate::exit::UsageError;
use anyhow::{Context, Result};
use hfm_core::control::monitor::PlausibilityMonitor;
use hfm_core::control::plan::{PlanFeedForward, PlanMonteCarloSpec, PlanTracker};
use hfm_core::control::spec::desired_path;
use hfm_core::control::{Actuation, Controller, LoopOptions, OpenLoop, RadialPid};
use hfm_rig::{open_serial, BoardLink, RigConfig, RigError, RigLoop, UdpMocap};
use std::sync::atomic::Ordering;
use std::sync::Arc;

/// The plan of `--plan`, checked against the loop: within `--tau-max`,
/// switching on the control grid, with the torque held for each tick.
fn load_plan(
    path: &std::path::Path,
    lo: &LoopOptions,
) -> Result<hfm_core::analysis::plan::TorquePlan> {
    let plan = hfm_io::plan::load_plan(path).context("--plan")?;
    plan.validate((-lo.tau_max, lo.tau_max))
        .map_err(|e| UsageError(format!("--plan {}: {}", path.display(), e)))?;
    for g in &plan.segments[1..] {
        let ticks = g.start * lo.rate;
        if (ticks - ticks.round()).abs() > 1e-6 {
            return Err(UsageError(format!(
                "--plan {}: the switch at {} s is not on the {} Hz control grid",
                path.display(),
                num(g.start),
                num(lo.rate)
            ))
            .into());
        }
    }
    if lo.actuation != Actuation::Continuous {
        return Err(UsageError(
            "--plan: a plan is played with the command held each tick, not as impulses (drop \
             --impulse)"
                .to_owned(),
        )
        .into());
    }
    Ok(plan)
}

/// Runs `hfm rig run`.
pub fn run(a: &RunArgs) -> Result<()> {
    reject_simulation_flags(&a.controller)?;
    let setup = common::setup(&a.chain, &a.solver)?;
    // The rig's plant is real: the spec's uncertainty is not used.
    let m = control_args::map(&a.controller, &setup)?;
    m.validate()?;
    let s = &m.spec;
    let mocap_addr = udp_addr(&a.mocap, "--mocap")?;
    let transform = a.calibration.as_ref().map(calibration).transpose()?;
    check_line(a.baud, s.loop_options.rate, a.max_unacked)?;
    let reach = setup.chain.reach();
    let r_max = a.r_max.unwrap_or(1.1 * reach);
    if !(a.r_min >= 0.0 && r_max > a.r_min) {
        return Err(UsageError(format!(
            "--r-min {} / --r-max {}: need 0 <= r-min < r-max (m)",
            num(a.r_min),
            num(r_max)
        ))
        .into());
    }
    for (flag, v) in [
        ("--mocap-timeout-ms", a.mocap_timeout_ms),
        ("--startup-timeout-ms", a.startup_timeout_ms),
    ] {
        common::positive(v, flag, "ms")?;
    }
    if !(1.0..=65535.0).contains(&a.watchdog_ms) {
        return Err(UsageError(format!(
            "--watchdog-ms {}: must lie in [1, 65535] ms (a protocol field)",
            num(a.watchdog_ms)
        ))
        .into());
    }
    let watchdog = secs(a.watchdog_ms, "--watchdog-ms", 1e-3)?;
    let mocap_source = a.monitor.source()?;
    let monitor_spec = a.monitor.spec(s.loop_options.rate)?;
    // A stop signal from here on is a safe stop (and removes the new log).
    let stop = stop_flag()?;
    // The log, before anything is computed or touches the hardware.
    if a.record.as_ref().is_some_and(|r| *r == a.log) {
        return Err(crate::exit::usage("--record: give another file than --log"));
    }
    let log_file = LogFile::open(&a.log, a.overwrite)?;
    let record_file = (a.record.as_ref())
        .map(|p| LogFile::open_for("--record", p, a.overwrite))
        .transpose()?;

    // The controller, before anything touches the hardware.
    let mut lo = s.loop_options;
    let plan = a.plan.as_ref().map(|p| load_plan(p, &lo)).transpose()?;
    // Also checks |tau0| <= --tau-max.
    let prepared = match &plan {
        Some(_) => None,
        None => Some(m.prepare(&setup)?),
    };
    let ff = match (&plan, &prepared) {
        (Some(p), _) => FeedForwardJson::of_plan(p),
        (None, Some(p)) => FeedForwardJson::of(s, p),
        (None, None) => unreachable!("a plan or a prepared torque"),
    };
    let (tau0, desired) = match (&plan, &prepared) {
        (Some(p), _) => (p.segments[0].torque, p.segments[0].torque),
        (None, Some(p)) => (p.tau0, p.desired),
        (None, None) => unreachable!("a plan or a prepared torque"),
    };
    if let Some(p) = &plan {
        lo.until_first_cycle = false;
        lo.duration = p.segments.last().map_or(0.0, |g| g.end);
    }
    let (mut ctl, desired): (Box<dyn Controller>, Option<f64>) = if let Some(p) = &plan {
        if a.open_loop {
            (Box::new(PlanFeedForward { plan: p.clone() }), None)
        } else {
            let pb = common::spinner("playing the plan's nominal path");
            let tracker = PlanTracker::new(
                &setup.chain,
                &setup.start,
                p,
                s.gains,
                lo.tau_max,
                PlanMonteCarloSpec::default().engage_time,
                (lo.rate, lo.duration),
                &lo.solver,
            );
            pb.finish_and_clear();
            (Box::new(tracker.context("the plan's nominal path")?), None)
        }
    } else if a.open_loop {
        if let Some(d) = s.desired_torque {
            return Err(UsageError(format!(
                "--desired-torque {}: there is no desired path with --open-loop",
                num(d)
            ))
            .into());
        }
        (Box::new(OpenLoop { tau0 }), None)
    } else {
        let pb = common::spinner("tracing the desired path");
        let path = desired_path(&setup.chain, &setup.start, desired, &lo)
            .with_context(|| format!("tracing the desired path of {} N m", num(desired)));
        pb.finish_and_clear();
        let mut pid = RadialPid::new(tau0, &path?, s.gains, lo.tau_max);
        pid.engage_angle = s.engage_angle;
        pid.hold_angle = s.hold_angle;
        (Box::new(pid), Some(desired))
    };
    let monitor = monitor_spec
        .map(|spec| {
            PlausibilityMonitor::new(
                &setup.chain,
                &setup.start,
                tau0,
                &spec,
                &setup.scenario.solver,
            )
        })
        .transpose()
        .context("setting up the plausibility monitor")?;
    let cfg = RigConfig {
        rate: lo.rate,
        duration: lo.duration,
        end_after_swept: lo
            .until_first_cycle
            .then_some(std::f64::consts::TAU * tau0.signum()),
        target: s.target(),
        tau_max: lo.tau_max,
        watchdog,
        mocap_timeout: secs(a.mocap_timeout_ms, "--mocap-timeout-ms", 1e-3)?,
        startup_timeout: secs(a.startup_timeout_ms, "--startup-timeout-ms", 1e-3)?,
        radius_limits: (a.r_min, r_max),
        max_unacked_ticks: a.max_unacked,
        transform,
        stop: Some(Arc::clone(&stop)),
        actuation: lo.actuation,
        feed_forward: tau0,
        max_foreign: a.monitor.max_foreign,
        ..RigConfig::default()
    };

    if stop.load(Ordering::SeqCst) {
        return Err(anyhow::Error::new(RigError::Interrupted)
            .context("the rig run was interrupted before it started"));
    }
    let port = open_serial(&a.serial, a.baud)
        .with_context(|| format!("opening serial port {}", a.serial))?;
    let mut board = BoardLink::new(port);
    let mut mocap =
        UdpMocap::bind(mocap_addr).with_context(|| format!("binding mocap to {mocap_addr}"))?;
    if let Some(src) = mocap_source {
        mocap = mocap.lock_to(src);
    }
    let mut log = std::io::BufWriter::new(log_file.start()?);
    let record = record_file.map(LogFile::start).transpose()?;
    common::eprint(&format!(
        "rig: {} at {} Hz, feed-forward {}{}; Ctrl-C stops safely\n",
        match (a.open_loop, &plan) {
            (true, _) => "open loop",
            (false, Some(_)) => "radial PID tracking the plan's nominal path",
            (false, None) => "radial PID",
        },
        num(lo.rate),
        match &plan {
            Some(p) => format!("the plan {}", hfm_io::plan::describe(p)),
            None => format!("{} N m", common::short(tau0)),
        },
        s.target()
            .map(|t| format!(", target ({}, {}) m", num(t[0]), num(t[1])))
            .unwrap_or_default()
    ));
    let mut rig_loop = RigLoop::new(cfg);
    if let Some(m) = monitor {
        rig_loop = rig_loop.with_monitor(m);
    }
    if let Some(file) = record {
        rig_loop = rig_loop.with_record(Box::new(file));
    }
    let (summary, result) = rig_loop.run_report(&mut board, &mut mocap, ctl.as_mut(), &mut log);
    drop(log);
    let report = Report {
        version: env!("CARGO_PKG_VERSION"),
        command: "rig run",
        parameters: Parameters {
            model: ModelJson::of(&setup.scenario),
            feed_forward: ff,
            target: s.target(),
            pid: (!a.open_loop).then(|| PidJson::of(s, m.preset)),
            desired_torque: desired,
            loop_: LoopJson::of(&lo),
            serial: a.serial.clone(),
            mocap: a.mocap.clone(),
            mocap_timeout_ms: a.mocap_timeout_ms,
            watchdog_ms: a.watchdog_ms,
            radius_limits: [a.r_min, r_max],
            mocap_source: a.monitor.mocap_source.clone(),
            max_foreign: a.monitor.max_foreign,
            monitor: monitor_spec,
        },
        ticks: summary.ticks,
        acked: summary.acked,
        corrupt_frames: summary.corrupt_frames,
        completed: summary.completed,
        swept_deg: summary.swept.to_degrees(),
        duration: summary.duration,
        miss_distance: summary.miss_distance,
        final_torque: summary.last_tau,
        timing: timing(&summary),
        mocap_sender: summary.mocap_sender.map(|m| m.to_string()),
        foreign_datagrams: summary.foreign_datagrams,
        monitor_peak: summary.monitor_peak,
        log: a.log.display().to_string(),
        record: a.record.as_ref().map(|p| p.display().to_string()),
    };
    common::eprint(&human(&report));
    if let Err(e) = result {
        let stopped = matches!(e, RigError::Interrupted);
        return Err(anyhow::Error::new(e).context(if stopped {
            "the rig run was interrupted"
        } else {
            "the rig run stopped"
        }));
    }
    if lo.until_first_cycle && !summary.completed {
        common::eprint(&format!(
            "warning: the first cycle did not complete within --max-duration {} s\n",
            num(lo.duration)
        ));
    }
    if a.json {
        common::print_json(&report)?;
    }
    Ok(())
}

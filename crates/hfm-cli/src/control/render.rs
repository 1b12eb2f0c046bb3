//! The human summary of `hfm control` (stderr).

use super::Report;
use crate::args::{list, num};
use crate::common;

/// The table of the closed and the open loop.
pub(super) fn human(r: &Report) -> String {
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

//! The human summary of `hfm pivot` (stderr) and its infeasible cases.

use super::Report;
use hfm_core::control::pivot::{Arm, Outcome};

fn arm_line(name: &str, o: &Outcome) -> String {
    match o {
        Outcome::None(reason) => format!("  {name}: no arm: {reason}\n"),
        Outcome::Ran(Arm {
            torque,
            approach: p,
        }) => {
            let mm = |v: Option<f64>| v.map_or_else(|| "-".into(), |x| format!("{:.3}", 1e3 * x));
            let onset = p
                .pivot_onset
                .map_or(String::new(), |t| format!(", touches the peg at {t:.3} s"));
            format!(
                "  {name}: torque {torque:.6} N m, arrives at {:.3} s{onset}; nearest approach \
                 spread {:.3} mm (median miss {} mm, p90 {}); at the arrival time spread {:.3} mm\n",
                p.arrival,
                1e3 * p.nearest_spread,
                mm(p.nearest.median),
                mm(p.nearest.p90),
                1e3 * p.at_arrival_spread,
            )
        }
    }
}

fn verdict(ratio: Option<f64>) -> String {
    match ratio {
        Some(r) if r < 1.0 => format!("spread ratio pivot / free = {r:.3}: the pivot reduces it\n"),
        Some(r) => format!("spread ratio pivot / free = {r:.3}: the pivot does not reduce it\n"),
        None => "no ratio: an arm did not run\n".into(),
    }
}

/// The summary.
pub(super) fn human(r: &Report) -> String {
    let p = &r.parameters;
    let mut out = format!(
        "Pivot study at ({}, {}) m: {} open-loop runs per arm, param error {} %, torque noise \
         {} %, seed {}; {} threads, {:.1} s\n",
        p.target[0],
        p.target[1],
        p.runs,
        100.0 * p.uncertainty.param_error,
        100.0 * p.uncertainty.torque_noise,
        p.seed,
        r.threads,
        r.wall_time
    );
    if let Some(c) = &r.comparison {
        out.push_str(&arm_line("free chain", &c.free));
        out.push_str(&arm_line("pivot", &c.pivot));
        out.push_str(&verdict(c.spread_ratio));
    }
    if let Some(s) = &r.search {
        out.push_str(&arm_line("free chain", &s.free));
        out.push_str(&format!(
            "{} peg positions: {} pivot on the way to the target, {} of them reduce the spread\n",
            s.trials.len(),
            s.pivoting,
            s.reducing
        ));
        if let Some(t) = s.best.map(|b| &s.trials[b]) {
            out.push_str(&format!(
                "best position ({}, {}) m, radius {} m: ",
                t.peg.x, t.peg.y, t.peg.radius
            ));
            out.push_str(&verdict(t.spread_ratio));
        }
    }
    if let Some(o) = &r.output {
        out.push_str(&format!("positions written to {o}\n"));
    }
    out
}

/// Why the study could not answer (exit 3), if it could not: the free chain
/// has no torque for the target, or no arm among the pegs pivots.
pub(super) fn infeasible(r: &Report) -> Option<String> {
    let (free, pivot) = match (&r.comparison, &r.search) {
        (Some(c), _) => (&c.free, c.pivot.arm().is_some()),
        (None, Some(s)) => (&s.free, s.pivoting > 0),
        (None, None) => return None,
    };
    match free {
        Outcome::None(reason) => Some(format!(
            "the free chain does not reach the target: {reason}"
        )),
        Outcome::Ran(_) if !pivot => Some(
            "no torque that reaches the target touches a peg before it (no pivot to compare)"
                .into(),
        ),
        Outcome::Ran(_) => None,
    }
}

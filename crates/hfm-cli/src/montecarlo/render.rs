//! The human summary of `hfm montecarlo` (stderr).

use super::Report;
use crate::args::num;
use crate::common;
use hfm_core::analysis::Distribution;

/// The spread beside the paper's, and the distributions.
pub(super) fn human(r: &Report) -> String {
    let p = &r.parameters;
    let u = &p.uncertainty;
    let sp = &r.spread;
    let desired = p.desired_torque.map_or(String::new(), |d| {
        format!(", desired path {} N m", common::short(d))
    });
    let mut out = format!(
        "Monte-Carlo: {} {}-loop runs, tau0 = {} N m{desired}; param error {} %, torque noise \
         {} %, measurement noise {} %, mocap noise {} m; seed {}; {} threads, {:.2} s\n",
        p.runs,
        p.mode,
        common::short(p.feed_forward.torque),
        common::short(100.0 * u.param_error),
        common::short(100.0 * u.torque_noise),
        common::short(100.0 * u.measurement_noise),
        num(u.mocap_noise),
        u.seed,
        r.threads,
        r.wall_time
    );
    if sp.angles == 0 {
        // The JSON's max of 0 then means no band, not a perfect repeatability.
        out.push_str(&format!(
            "TCP spread: no band, no swept angle (every {} deg) was reached by every run\n",
            num(p.phi_step_deg)
        ));
    } else {
        out.push_str(&spread_lines(r));
    }
    let dist = |d: &Distribution, scale: f64, unit: &str, never: &str| {
        let f = |v: Option<f64>| v.map_or_else(|| "-".into(), |x| format!("{:.3}", x * scale));
        format!(
            "median {} {unit}, p10 {}, p90 {}; {never} in {} of {} runs\n",
            f(d.median),
            f(d.p10),
            f(d.p90),
            d.never,
            d.runs
        )
    };
    if let Some(d) = &r.convergence_angle_deg {
        out.push_str("convergence angle: ");
        out.push_str(&dist(d, 1.0, "deg", "never converged"));
    }
    if let Some(d) = &r.miss_distance {
        out.push_str("miss distance to the target: ");
        out.push_str(&dist(d, 1e3, "mm", "never passed its angle"));
    }
    if let Some(a) = &r.approach {
        out.push_str(&format!(
            "nearest approach to the target within {:.3} s: spread {:.3} mm; ",
            a.horizon,
            1e3 * a.nearest_spread
        ));
        out.push_str(&dist(&a.nearest, 1e3, "mm", "no path"));
        out.push_str(&format!(
            "TCP at the nominal arrival ({:.3} s): spread {:.3} mm; |TCP - target| ",
            a.arrival,
            1e3 * a.at_arrival_spread
        ));
        out.push_str(&dist(&a.at_arrival, 1e3, "mm", "no path"));
        if let Some(t) = a.pivot_onset {
            out.push_str(&format!(
                "the nominal path touches a peg at {t:.3} s, before it reaches the target\n"
            ));
        }
    }
    if let Some(o) = &r.output {
        out.push_str(&format!("bands written to {o}\n"));
    }
    out
}

/// The spread's lines, at the angles every run reached.
fn spread_lines(r: &Report) -> String {
    let p = &r.parameters;
    let sp = &r.spread;
    format!(
        "TCP spread sqrt(var x + var y) at {} of {} angles (every {} deg):\n\
         \x20 max  {:.4} cm = {:.2} % of the length {} m{}   (paper: {} cm = {} %)\n\
         \x20 mean {:.4} cm = {:.2} %   (paper: {} cm)\n",
        sp.angles,
        sp.angles_total,
        num(p.phi_step_deg),
        sp.max_cm,
        sp.max_pct_of_length,
        common::short(sp.chain_length),
        sp.max_at_deg
            .map_or(String::new(), |d| format!(" at {} deg", common::short(d))),
        num(r.paper.max_spread_cm),
        num(r.paper.max_spread_pct_of_length),
        sp.mean_cm,
        sp.mean_pct_of_length,
        num(r.paper.mean_spread_cm),
    )
}

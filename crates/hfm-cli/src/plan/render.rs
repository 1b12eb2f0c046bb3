//! The human summary of `hfm plan` (stderr): the chosen plan, the tuned
//! tracking gains and the Monte Carlo.

use crate::args::num;
use hfm_core::analysis::plan::{PlanOptions, PlanSolution};
use hfm_core::control::plan::PlanStudy;
use hfm_io::plan::describe;

/// The plan `best` of `study`, chosen by `o`'s objective and passing the
/// target `[x, y]` (m) `miss` m away re-simulated; the search took `wall` s.
pub(super) fn human(
    study: &PlanStudy,
    best: &PlanSolution,
    miss: f64,
    o: &PlanOptions,
    [x, y]: [f64; 2],
    wall: f64,
) -> String {
    let run = &study.run;
    let mut out = format!(
        "{} plans found{} in {:.1} s; the first by {}: {}; passes ({}, {}) m at {} s \
         at {:.3} m/s{} (peak torque {} N m), {:.2e} m away re-simulated at rtol \
         1e-12\n",
        run.plans.len(),
        run.horizon
            .map_or(String::new(), |h| format!(" passing within {} s", num(h))),
        wall,
        o.objective.name(),
        describe(&best.plan),
        num(x),
        num(y),
        num(best.passage_time),
        best.speed,
        best.top_speed.map_or(String::new(), |v| format!(
            ", at most {v:.3} m/s on the way"
        )),
        num(best.peak_torque),
        miss
    );
    if let Some(g) = &study.gain_tuning {
        let medians: Vec<String> = (g.scales.iter().zip(&g.medians))
            .map(|(s, m)| format!("{} x: {:.2} mm", num(*s), 1e3 * m))
            .collect();
        out.push_str(&format!(
            "tracking gains tuned on {} plants of seed {}: median nearest approach {}; \
             chosen {} x the default (Kp {} N m/m, Ki {} N m/(m s))\n",
            g.runs,
            g.seed,
            medians.join(", "),
            num(g.scale),
            num(g.gains.kp),
            num(g.gains.ki)
        ));
    }
    if let Some(m) = &study.monte_carlo {
        out.push_str(&format!(
            "{} runs {} (5 % parameter error, 2 % noise): nearest approach to the \
             target median {:.2} mm, 90 % {:.2} mm, max {:.2} mm; passage points \
             spread {:.2} mm\n",
            m.distances.len(),
            if m.closed {
                "tracking the nominal path"
            } else {
                "open loop"
            },
            1e3 * m.distance.median.unwrap_or(f64::NAN),
            1e3 * m.distance.p90.unwrap_or(f64::NAN),
            1e3 * m.max_distance,
            1e3 * m.spread
        ));
    }
    out
}

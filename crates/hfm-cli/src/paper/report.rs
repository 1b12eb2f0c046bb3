//! `report.md` of `hfm paper`: the claims beside this run's values, the
//! parameters and the figures, in Markdown.

use super::Summary;
use crate::common;

/// The report of a run whose summary is `s`, on the chain of `caption`.
pub fn report_md(s: &Summary, caption: &str, targets: &[String], fit_line: &str) -> String {
    let (m, p) = (&s.parameters.model, &s.parameters.study);
    let mut md = format!(
        "# Reproduction of the paper with hfm {}\n\n\
         Chain: {}. Solver and chain from the flags (defaults: the paper's rig, MODEL.md).\n\
         Wall time: {:.1} s.\n\n\
         ## Claims\n\n\
         | claim | paper | hfm |\n| --- | --- | --- |\n",
        s.version, caption, s.wall_time
    );
    for c in &s.claims {
        md.push_str(&format!("| {} | {} | {} |\n", c.claim, c.paper, c.hfm));
    }
    if let Some(f) = &s.future_work {
        md.push_str(&format!(
            "\n## Future work, tried\n\n\
             The paper's closing hypothesis with one frictionless peg at ({}, {}) m, radius {} m \
             (docs/obstacles.md), and its elastic manipulators as torsional springs in the \
             passive joints and as extensible links (docs/extensible.md; coverage grid {}, \
             rtol = atol = {:e}):\n\n\
             | claim | paper | hfm |\n| --- | --- | --- |\n",
            f.peg.x,
            f.peg.y,
            f.peg.radius,
            hfm_study::future::FUTURE.grid,
            hfm_study::future::FUTURE.tol
        ));
        for c in &f.claims {
            md.push_str(&format!("| {} | {} | {} |\n", c.claim, c.paper, c.hfm));
        }
    }
    let list = |v: &[f64]| {
        v.iter()
            .map(|x| common::short(*x))
            .collect::<Vec<_>>()
            .join(", ")
    };
    md.push_str(&format!(
        "\n## Parameters\n\n\
         - chain: {}; solver: `{}`\n\
         - Fig. 3 torques: {} N m, start 0 deg at rest\n\
         - coverage: continuous torque range [{}, {}] N m, starts {} deg, grid {} cells\n\
         - Monte-Carlo: {} runs, seed {}, parameter error {} %, torque and measurement noise {} %, \
           open-loop torques {} N m\n\
         - loop: {} Hz, radial PID Kp {} Ki {} Kd {} (hfm's defaults), feed-forward {} N m, \
           desired path {} N m, threshold {} mm, watched at {} deg; Fig. 8 seed {}, \
           convergence statistics over seeds 0..{}\n\
         - identification: two synthetic 1000 Hz recordings (0.03, 0.07 N m, 0.5 mm noise, \
           seed {}); {}\n",
        caption,
        serde_json::to_string(&m.solver).unwrap_or_default(),
        list(&p.fig3_torques),
        p.coverage_torque_range[0],
        p.coverage_torque_range[1],
        list(&p.coverage_starts_deg),
        p.grid,
        p.runs,
        p.monte_carlo_seed,
        100.0 * p.param_error,
        100.0 * p.noise,
        list(&p.bands_torques),
        p.rate,
        p.kp,
        p.ki,
        p.kd,
        p.control_torque,
        p.control_desired_torque,
        1e3 * p.threshold,
        p.watch_deg,
        p.control_seed,
        p.convergence_seeds,
        p.fit_seed,
        fit_line
    ));
    for t in targets {
        md.push_str(&format!("- {t}\n"));
    }
    if !s.warnings.is_empty() {
        md.push_str("\n## Warnings\n\n");
        for w in &s.warnings {
            md.push_str(&format!("- {w}\n"));
        }
    }
    md.push_str("\n## Figures\n\n");
    for f in &s.files {
        if f.ends_with(".png") || f.ends_with(".gif") {
            md.push_str(&format!("### {f}\n\n![]({f})\n\n"));
        } else if f != "report.md" {
            md.push_str(&format!("- [{f}]({f})\n\n"));
        }
    }
    md
}

//! The Pareto figure of `hfm design` and its human summary (stderr).

use super::Report;
use anyhow::Result;
use hfm_plot::{DesignPoint, ParetoView};
use hfm_study::design::DesignStudy;

/// The Pareto figure of a study.
pub(super) fn pareto(r: &DesignStudy, format: hfm_plot::Format) -> Result<Vec<u8>> {
    let designs: Vec<DesignPoint> = (r.rows.iter().zip(&r.pareto))
        .map(|(row, &front)| DesignPoint {
            coverage: row.figures.coverage,
            spread: row.figures.spread,
            links: row.design.links,
            front,
            label: format!(" #{} {}", row.design.index, row.design.profile.name()),
        })
        .collect();
    let caption = format!(
        "{} designs; coverage from the start at 0 deg, torques within each design's limit; \
         closed loop, 5 % parameter error, 2 % noise",
        r.rows.len()
    );
    Ok(hfm_plot::render(
        &ParetoView { designs: &designs },
        format,
        &hfm_plot::Options::with_caption(caption),
    )?)
}

pub(super) fn human(r: &Report) -> String {
    let mut s = format!(
        "hfm design: {} designs in {:.1} s on {} threads; the Pareto front of coverage \
         (one start, more is better) against the closed loop's largest spread (less is \
         better), {} designs:\n",
        r.designs,
        r.wall_time,
        r.threads,
        r.front.len()
    );
    s.push_str("  #  links  length m  mass kg  profile    damping    limit N m  coverage  spread mm  window deg\n");
    for row in &r.front {
        let (d, f) = (&row.design, &row.figures);
        s.push_str(&format!(
            "{:>3}  {:>5}  {:>8.4}  {:>7.4}  {:<9}  {:>9.2e}  {:>9.3}  {:>7.2} %  {:>9.3}  {:>10.1}\n",
            d.index,
            d.links,
            d.total_length,
            d.total_mass,
            d.profile.name(),
            d.damping,
            d.torque_limit,
            100.0 * f.coverage,
            1e3 * f.spread,
            f.window_deg
        ));
    }
    if let Some(o) = &r.output {
        s.push_str(&format!("every design: {o}\n"));
    }
    s
}

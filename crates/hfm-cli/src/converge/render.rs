//! The report of `hfm converge`: its JSON document and its human table.

use crate::args::num;
use crate::common;
use hfm_core::analysis::converge::{ConvergenceRow, Rope};
use hfm_core::analysis::rope_fit::ThreeLinkFit;
use serde::Serialize;

#[derive(Debug, Clone, Serialize)]
pub struct Parameters {
    pub rope: Rope,
    pub splits: Vec<usize>,
    pub finest: usize,
    pub torque: f64,
    pub duration: f64,
    pub sample_interval: f64,
    pub solver: hfm_io::scenario::SolverSection,
}

#[derive(Debug, Clone, Serialize)]
pub struct Report {
    pub version: &'static str,
    pub command: &'static str,
    pub parameters: Parameters,
    pub rows: Vec<ConvergenceRow>,
    pub three_link_fit: Option<ThreeLinkFit>,
    pub wall_time: f64,
}

pub fn human(r: &Report) -> String {
    let p = &r.parameters;
    let mut out = format!(
        "rope {} m, {} kg, bending dissipation {} N m^2 s/rad, base joint {} N m s/rad; \
         {} N m for {} s from rest, sampled every {} s; reference: N = {} ({:.2} s)\n",
        num(p.rope.length),
        num(p.rope.mass),
        common::short(p.rope.bending_damping),
        num(p.rope.base_damping),
        num(p.torque),
        num(p.duration),
        num(p.sample_interval),
        p.finest,
        r.wall_time
    );
    if p.rope.bending_stiffness > 0.0 {
        out.push_str(&format!(
            "bending stiffness EI = {} N m^2: inner joints get k = EI N / L (N = 3: {} N m/rad)\n",
            common::short(p.rope.bending_stiffness),
            common::short(p.rope.inner_stiffness(3))
        ));
    }
    out.push_str(&format!(
        "{:>5} {:>12} {:>14} {:>13} {:>12} {:>7}\n",
        "N", "path dist m", "equal-time m", "at end m", "inner b", "steps"
    ));
    for row in &r.rows {
        out.push_str(&format!(
            "{:>5} {:>12.3e} {:>14.3e} {:>13.3e} {:>12.3e} {:>7}\n",
            row.links,
            row.path_distance,
            row.max_distance,
            row.end_distance,
            row.inner_damping,
            row.steps
        ));
    }
    if let Some(t) = &r.three_link_fit {
        out.push_str(&format!(
            "3-link model fitted to the {}-link rope ({} samples at {} Hz, noise {} m, seed {}):\n\
             \x20 start values b = [{}] N m s/rad: RMS {:.3} mm\n",
            t.recording.links,
            t.recording.samples,
            num(t.recording.rate),
            num(t.recording.noise),
            t.recording.seed,
            t.start_damping
                .iter()
                .map(|&b| common::short(b))
                .collect::<Vec<_>>()
                .join(", "),
            1e3 * t.start_rms
        ));
        if let Some(best) = t.scan.iter().min_by(|a, b| a.rms.total_cmp(&b.rms)) {
            out.push_str(&format!(
                "  scan of a common damping, {}..{} x the start values: lowest RMS {:.3} mm at \
                 [{}] N m s/rad\n",
                num(t.scan[0].scale),
                num(t.scan[t.scan.len() - 1].scale),
                1e3 * best.rms,
                best.damping
                    .iter()
                    .map(|&b| common::short(b))
                    .collect::<Vec<_>>()
                    .join(", ")
            ));
        }
        let fits = std::iter::once(("common", &t.common))
            .chain(t.per_joint.iter().map(|f| ("per joint", f)));
        for (what, f) in fits {
            let est = f
                .estimates
                .iter()
                .map(|e| {
                    format!(
                        "{} = {} +- {:.2e} {}",
                        e.name,
                        common::short(e.value),
                        e.std_error,
                        e.unit
                    )
                })
                .collect::<Vec<_>>()
                .join(", ");
            out.push_str(&format!(
                "  {what}: {est}; RMS {:.3} mm ({:.1} x the noise), autocorrelation {:.2}, {} \
                 iterations{}\n",
                1e3 * f.rms,
                f.rms_over_noise,
                f.autocorrelation,
                f.iterations,
                if f.converged { "" } else { ", NOT converged" }
            ));
        }
    }
    out
}

//! The human summary of `hfm identify` (stderr): the recordings, the
//! estimates and their correlation, the residuals, the validation and the
//! files written.

use super::Report;
use crate::common;
use hfm_io::recording::TorqueSummary;

pub fn human(r: &Report) -> String {
    let samples: usize = r.recordings.iter().map(|x| x.frames).sum();
    let missing: usize = r.recordings.iter().map(|x| x.missing).sum();
    let mut out = format!(
        "fitted {} recording(s), {samples} frames ({missing} missing), in {:.2} s: {} \
         iterations, {}\n",
        r.recordings.len(),
        r.wall_time,
        r.iterations,
        if r.converged {
            "converged"
        } else {
            "NOT converged"
        }
    );
    for (i, x) in r.recordings.iter().enumerate() {
        let tau = match &x.torque {
            TorqueSummary::Constant { value } => format!("{} N m", common::short(*value)),
            TorqueSummary::Column { column, min, max } => format!(
                "column {column} ({}..{} N m)",
                common::short(*min),
                common::short(*max)
            ),
            TorqueSummary::Commands {
                count, min, max, ..
            } => format!(
                "{count} recorded commands ({}..{} N m)",
                common::short(*min),
                common::short(*max)
            ),
        };
        out.push_str(&format!(
            "  recording {i}: {} (marker {}, {} frames at {} Hz), torque {tau}\n",
            x.file,
            x.marker,
            x.frames,
            common::short(x.rate)
        ));
    }
    let g = &r.parameters.fit.frame_guess;
    if g.source == "base-markers" {
        out.push_str(&format!(
            "  frame start value from the base markers: rotation {:.2} deg, origin {:.4}, {:.4} m\n",
            g.rotation_deg.unwrap_or(f64::NAN),
            g.x.unwrap_or(f64::NAN),
            g.y.unwrap_or(f64::NAN)
        ));
    }
    let width = r
        .estimates
        .iter()
        .map(|e| e.name.len())
        .max()
        .unwrap_or(0)
        .max(9);
    out.push_str(&format!(
        "  {:<width$} {:>14} {:>12} {:>9} {:>27}  unit\n",
        "parameter",
        "value",
        "std error",
        "rel",
        format!("{} % interval", common::short(100.0 * r.confidence))
    ));
    for e in &r.estimates {
        let rel = if e.value != 0.0 && e.unit != "deg" && e.unit != "s" && e.unit != "m" {
            format!("{:.3} %", 100.0 * e.std_error / e.value.abs())
        } else {
            String::new()
        };
        let interval = match e.interval {
            Some([lo, hi]) => format!("[{}, {}]", common::short(lo), common::short(hi)),
            None => "not identified".into(),
        };
        out.push_str(&format!(
            "  {:<width$} {:>14} {:>12} {:>9} {:>27}  {}{}\n",
            e.name,
            common::short(e.value),
            format!("{:.2e}", e.std_error),
            rel,
            interval,
            e.unit,
            if e.at_bound { "  (on its bound)" } else { "" }
        ));
        if let Some([lo, hi]) = e.profile {
            out.push_str(&format!(
                "  {:<width$} {:>14} {:>12} {:>9} {:>27}  profile likelihood\n",
                "",
                "",
                "",
                "",
                format!("[{}, {}]", common::short(lo), common::short(hi)),
            ));
        }
    }
    for g in &r.unidentified {
        out.push_str(&format!(
            "  not identified one by one: {} (flat direction, eigenvalue ratio {:.1e})\n",
            g.parameters.join(", "),
            g.eigenvalue_ratio
        ));
        for c in &g.identified {
            let terms: Vec<String> = (c.coefficients.iter())
                .map(|(n, k)| format!("{k:+.4} {n}"))
                .collect();
            out.push_str(&format!(
                "    identified: {} = {:.6e} +- {:.2e}\n",
                terms.join(" "),
                c.value,
                c.std_error
            ));
        }
    }
    let c = &r.correlation;
    if c.names.len() > 1 {
        out.push_str("correlation:\n");
        out.push_str(&format!("  {:<w$}", "", w = width + 4));
        for j in 0..c.names.len() {
            out.push_str(&format!(" {:>6}", format!("[{j}]")));
        }
        out.push('\n');
        for (i, row) in c.matrix.iter().enumerate() {
            out.push_str(&format!(
                "  {:<w$}",
                format!("[{i}] {}", c.names[i]),
                w = width + 4
            ));
            for v in row {
                out.push_str(&format!(" {v:>6.3}"));
            }
            out.push('\n');
        }
    }
    out.push_str(&format!(
        "residual RMS {:.4} mm per axis ({:.2} x the expected noise {} mm); per recording: {} mm\n",
        1e3 * r.rms,
        r.rms_over_noise,
        common::short(1e3 * r.parameters.fit.expected_noise),
        r.rms_per_recording
            .iter()
            .map(|v| format!("{:.4}", 1e3 * v))
            .collect::<Vec<_>>()
            .join(", ")
    ));
    out.push_str(&format!(
        "lag-1 autocorrelation of the residuals (white noise: ~0): {}\n",
        r.autocorrelation
            .iter()
            .map(|v| format!("{v:.3}"))
            .collect::<Vec<_>>()
            .join(", ")
    ));
    if let Some(rb) = &r.robust {
        out.push_str(&format!(
            "Huber's loss: robust scale {:.4} mm, threshold {:.4} mm; RMS of the inliers {:.4} mm; \
             {} outlier(s){}\n",
            1e3 * rb.scale,
            1e3 * rb.threshold,
            1e3 * rb.rms_inliers,
            rb.outliers.len(),
            if rb.outliers.is_empty() { "" } else { ":" }
        ));
        for o in rb.outliers.iter().take(20) {
            out.push_str(&format!(
                "  recording {} sample {} (t = {:.4} s): residual ({:.3}, {:.3}) mm\n",
                o.recording,
                o.sample,
                o.t,
                1e3 * o.residual[0],
                1e3 * o.residual[1]
            ));
        }
        if rb.outliers.len() > 20 {
            out.push_str(&format!(
                "  ... {} more (see --json)\n",
                rb.outliers.len() - 20
            ));
        }
    }
    for v in r.validation.iter().flatten() {
        out.push_str(&format!(
            "held out {}: predicted to {:.4} mm RMS per axis ({:.2} x the fit's), onset {:.2} ms\n",
            v.file,
            1e3 * v.rms,
            v.rms / r.rms,
            1e3 * v.onset
        ));
    }
    for f in r.cross_validation.iter().flatten() {
        out.push_str(&format!(
            "left out {}: predicted to {:.4} mm RMS by the fit to the others ({:.4} mm)\n",
            f.held_out,
            1e3 * f.rms_held_out,
            1e3 * f.fit_rms
        ));
    }
    if let Some(sel) = &r.model_selection {
        out.push_str(match sel.split {
            hfm_core::identify::selection::Split::Equal => {
                "model selection (equal links of the chain's length and mass):\n"
            }
            hfm_core::identify::selection::Split::Rope => {
                "model selection (a rope of the chain's length and mass split into N):\n"
            }
        });
        out.push_str("  links     rms mm          AIC          BIC  held out mm\n");
        for m in &sel.models {
            out.push_str(&format!(
                "  {:>5} {:>10.4} {:>12.1} {:>12.1} {:>12}{}\n",
                m.links,
                1e3 * m.rms,
                m.aic,
                m.bic,
                m.cv_rms.map_or("-".into(), |v| format!("{:.4}", 1e3 * v)),
                if Some(m.links) == sel.chosen {
                    "  * smallest BIC"
                } else {
                    ""
                }
            ));
        }
    }
    if let Some(files) = &r.report {
        out.push_str(&format!(
            "report written: {}\n",
            files.first().map_or("", String::as_str)
        ));
    }
    for (what, o) in [
        ("scenario", &r.scenario_out),
        ("overlay", &r.overlay),
        ("calibration", &r.calibration_out),
    ] {
        if let Some(o) = o {
            out.push_str(&format!("{what} written to {o}\n"));
        }
    }
    out
}

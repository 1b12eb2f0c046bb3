//! The report of an identification: one self-contained HTML page (its
//! figures embedded as PNG data) and the same figures as PNG files. What it
//! shows: recorded against fitted paths and the residuals over time per
//! recording, the residuals' spectra, the parameter table with intervals
//! (and profile intervals), the parameters not identified, the correlation
//! matrix as a picture, the optimisation trace, the outliers of a robust
//! fit, the validation on held-out recordings, cross-validation and model
//! selection, and the warnings.

use crate::error::Result;
use crate::fit_diagnostics::{CorrelationView, SpectrumView, TraceView};
use crate::{fit_caption, render, FitSeries, FitView, Format, Options};
use base64::Engine;
use hfm_core::identify::diagnostics::{residual_spectra, DEFAULT_SEGMENT};
use hfm_core::identify::report::{estimates, Correlation, TraceReport};
use hfm_core::identify::selection::LinkModel;
use hfm_core::identify::{Fit, Observation};

/// What [`fit_report`] reports.
#[derive(Debug, Clone, Copy)]
pub struct FitReportView<'a> {
    /// The page's heading.
    pub title: &'a str,
    /// Who wrote it (e.g. `hfm 0.1.0`, the command line).
    pub generated_by: &'a str,
    /// The fitted recordings.
    pub recordings: &'a [Observation],
    /// Their labels (file names).
    pub labels: &'a [String],
    /// The fit.
    pub fit: &'a Fit,
    /// The expected marker noise per axis, m.
    pub expected_noise: f64,
    /// The held-out recordings: label, prediction RMS (m).
    pub validation: &'a [(String, f64)],
    /// Leave-one-out folds: the recording left out, its prediction RMS
    /// and the fit's RMS to the others (m).
    pub cross_validation: &'a [(String, f64, f64)],
    /// Model selection, with the chosen number of links.
    pub selection: &'a [LinkModel],
    /// The number of links chosen by the selection.
    pub chosen: Option<usize>,
    /// Every warning of the fit.
    pub warnings: &'a [String],
}

/// The report's files: `index.html` first, then the PNGs it embeds.
pub fn fit_report(v: &FitReportView) -> Result<Vec<(String, Vec<u8>)>> {
    let fit = v.fit;
    let mut figures: Vec<(&str, &str, Vec<u8>)> = Vec::new();
    let series = FitSeries::of_fit(v.recordings, fit, v.labels);
    figures.push((
        "fit.png",
        "Recorded against fitted TCP paths, and the residual magnitude over time",
        render(
            &FitView { series: &series },
            Format::Png,
            &Options::with_caption(fit_caption(fit)),
        )?,
    ));
    let spectra = residual_spectra(v.recordings, fit, DEFAULT_SEGMENT);
    let rate = (v.recordings.first())
        .and_then(|r| {
            let n = r.t.len();
            (n > 1).then(|| (n - 1) as f64 / (r.t[n - 1] - r.t[0]))
        })
        .unwrap_or(0.0);
    let labelled: Vec<(&str, &_)> = (v.labels.iter().map(String::as_str))
        .zip(&spectra)
        .collect();
    figures.push((
        "spectrum.png",
        "Power spectrum of the residuals: flat at the marker noise for a model that \
         explains the motion; a peak is motion it misses",
        render(
            &SpectrumView {
                series: &labelled,
                noise_level: (rate > 0.0).then(|| 2.0 * v.expected_noise * v.expected_noise / rate),
            },
            Format::Png,
            &Options::default(),
        )?,
    ));
    let corr = Correlation::of(fit);
    if corr.names.len() > 1 {
        figures.push((
            "correlation.png",
            "Correlation of the estimates (in the fitted coordinates: logarithms of \
             damping, masses and stiffness)",
            render(
                &CorrelationView {
                    names: &corr.names,
                    matrix: &corr.matrix,
                },
                Format::Png,
                &Options::default(),
            )?,
        ));
    }
    let trace = TraceReport::of(fit);
    if !trace.steps.is_empty() {
        figures.push((
            "trace.png",
            "The optimisation: residual RMS and each estimate's way to its value",
            render(
                &TraceView {
                    names: &trace.names,
                    steps: &trace.steps,
                },
                Format::Png,
                &Options::default(),
            )?,
        ));
    }
    let html = page(v, &figures, &trace);
    let mut files = vec![("index.html".to_string(), html.into_bytes())];
    files.extend(figures.into_iter().map(|(n, _, b)| (n.to_string(), b)));
    Ok(files)
}

/// HTML-escaped text.
fn esc(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// A number with 6 significant digits, or a dash for a non-finite one.
fn g(v: f64) -> String {
    if v.is_finite() {
        hfm_core::text::short(v)
    } else {
        "-".into()
    }
}

fn table(head: &[&str], rows: &[Vec<String>]) -> String {
    let mut t = String::from("<table><thead><tr>");
    for h in head {
        t.push_str(&format!("<th>{}</th>", esc(h)));
    }
    t.push_str("</tr></thead><tbody>");
    for r in rows {
        t.push_str("<tr>");
        for c in r {
            t.push_str(&format!("<td>{}</td>", esc(c)));
        }
        t.push_str("</tr>");
    }
    t.push_str("</tbody></table>");
    t
}

const STYLE: &str = "body{font-family:DejaVu Sans,Helvetica,Arial,sans-serif;max-width:1200px;\
margin:2em auto;padding:0 1em;color:#222}h1{font-size:1.6em}h2{font-size:1.25em;margin-top:2em;\
border-bottom:1px solid #ccc}table{border-collapse:collapse;margin:.5em 0}th,td{border:1px solid \
#ccc;padding:.25em .6em;text-align:right;font-variant-numeric:tabular-nums}th{background:#f3f3f3}\
td:first-child{text-align:left}img{max-width:100%;border:1px solid #ddd}.warn{color:#a40}\
.muted{color:#666}figure{margin:1em 0}";

fn page(v: &FitReportView, figures: &[(&str, &str, Vec<u8>)], trace: &TraceReport) -> String {
    let fit = v.fit;
    let b64 = base64::engine::general_purpose::STANDARD;
    let mut h = format!(
        "<!DOCTYPE html><html lang=\"en\"><head><meta charset=\"utf-8\"><title>{}</title>\
         <style>{STYLE}</style></head><body><h1>{}</h1><p class=\"muted\">{}</p>",
        esc(v.title),
        esc(v.title),
        esc(v.generated_by)
    );
    let frames: usize = v.recordings.iter().map(|r| r.t.len()).sum();
    h.push_str(&format!(
        "<p>{} recording(s), {frames} frames; {} iterations, {}; residual RMS {:.4} mm per \
         axis ({:.2} times the expected marker noise of {:.3} mm).</p>",
        v.recordings.len(),
        fit.iterations,
        if fit.converged {
            "converged"
        } else {
            "<b>not converged</b>"
        },
        1e3 * fit.rms,
        fit.rms / v.expected_noise,
        1e3 * v.expected_noise
    ));
    if !v.warnings.is_empty() {
        h.push_str("<h2>Warnings</h2><ul>");
        for w in v.warnings {
            h.push_str(&format!("<li class=\"warn\">{}</li>", esc(w)));
        }
        h.push_str("</ul>");
    }
    h.push_str(&format!(
        "<h2>Parameters</h2><p>Intervals at {} %: Student's t on the linearized covariance \
         (in the logarithm for damping, masses and stiffness){}.</p>",
        hfm_core::text::short(100.0 * fit.confidence),
        if fit.estimates.iter().any(|e| e.profile.is_some()) {
            "; profile likelihood where asked"
        } else {
            ""
        }
    ));
    let rows: Vec<Vec<String>> = estimates(fit)
        .iter()
        .map(|e| {
            vec![
                e.name.clone(),
                g(e.value),
                g(e.std_error),
                e.interval.map_or("not identified".into(), |[a, b]| {
                    format!("[{}, {}]", g(a), g(b))
                }),
                e.profile
                    .map_or(String::new(), |[a, b]| format!("[{}, {}]", g(a), g(b))),
                if e.at_bound { "yes" } else { "" }.into(),
                e.unit.clone(),
            ]
        })
        .collect();
    h.push_str(&table(
        &[
            "parameter",
            "value",
            "std error",
            "interval",
            "profile interval",
            "on a bound",
            "unit",
        ],
        &rows,
    ));
    for u in &fit.unidentified {
        h.push_str(&format!(
            "<p class=\"warn\">Not identified one by one: {} (eigenvalue ratio {:.1e}). \
             Identified combinations:</p><ul>",
            esc(&u.parameters.join(", ")),
            u.eigenvalue_ratio
        ));
        for c in &u.identified {
            let terms: Vec<String> = (c.coefficients.iter())
                .map(|(n, k)| format!("{k:+.4} {n}"))
                .collect();
            h.push_str(&format!(
                "<li>{} = {:.6e} &plusmn; {:.2e}</li>",
                esc(&terms.join(" ")),
                c.value,
                c.std_error
            ));
        }
        h.push_str("</ul>");
    }
    let per: Vec<Vec<String>> = (v.labels.iter().enumerate())
        .map(|(i, l)| {
            vec![
                l.clone(),
                format!(
                    "{:.4}",
                    1e3 * fit.rms_per_recording.get(i).copied().unwrap_or(f64::NAN)
                ),
                format!(
                    "{:.3}",
                    fit.autocorrelation.get(i).copied().unwrap_or(f64::NAN)
                ),
                g(fit.onsets.get(i).copied().unwrap_or(f64::NAN)),
            ]
        })
        .collect();
    h.push_str("<h2>Recordings</h2>");
    h.push_str(&table(
        &[
            "recording",
            "RMS (mm)",
            "lag-1 autocorrelation",
            "motor acts at (s)",
        ],
        &per,
    ));
    for (name, caption, bytes) in figures {
        h.push_str(&format!(
            "<figure><img alt=\"{}\" src=\"data:image/png;base64,{}\"><figcaption>{} \
             (<a href=\"{}\">{}</a>)</figcaption></figure>",
            esc(name),
            b64.encode(bytes),
            esc(caption),
            esc(name),
            esc(name)
        ));
    }
    if let Some(rb) = &fit.robust {
        h.push_str(&format!(
            "<h2>Robust fit</h2><p>Huber's loss: robust scale {:.4} mm, threshold {:.4} mm, \
             RMS of the inliers {:.4} mm; {} outlier(s).</p>",
            1e3 * rb.scale,
            1e3 * rb.threshold,
            1e3 * rb.rms_inliers,
            rb.outliers.len()
        ));
        let rows: Vec<Vec<String>> = (rb.outliers.iter().take(200))
            .map(|o| {
                vec![
                    v.labels.get(o.recording).cloned().unwrap_or_default(),
                    o.sample.to_string(),
                    format!("{:.4}", o.t),
                    format!("{:.3}", 1e3 * o.residual[0]),
                    format!("{:.3}", 1e3 * o.residual[1]),
                ]
            })
            .collect();
        if !rows.is_empty() {
            h.push_str(&table(
                &[
                    "recording",
                    "sample",
                    "t (s)",
                    "residual x (mm)",
                    "residual y (mm)",
                ],
                &rows,
            ));
        }
    }
    if !v.validation.is_empty() || !v.cross_validation.is_empty() {
        h.push_str("<h2>Validation</h2>");
    }
    if !v.validation.is_empty() {
        let rows: Vec<Vec<String>> = (v.validation.iter())
            .map(|(l, r)| {
                vec![
                    l.clone(),
                    format!("{:.4}", 1e3 * r),
                    format!("{:.2}", r / fit.rms),
                ]
            })
            .collect();
        h.push_str(&table(
            &[
                "held-out recording",
                "prediction RMS (mm)",
                "over the fit's RMS",
            ],
            &rows,
        ));
    }
    if !v.cross_validation.is_empty() {
        let rows: Vec<Vec<String>> = (v.cross_validation.iter())
            .map(|(l, r, f)| {
                vec![
                    l.clone(),
                    format!("{:.4}", 1e3 * r),
                    format!("{:.4}", 1e3 * f),
                ]
            })
            .collect();
        h.push_str(&table(
            &[
                "left out",
                "its prediction RMS (mm)",
                "fit to the others, RMS (mm)",
            ],
            &rows,
        ));
    }
    if !v.selection.is_empty() {
        h.push_str("<h2>Model selection</h2>");
        let rows: Vec<Vec<String>> = (v.selection.iter())
            .map(|m| {
                vec![
                    format!(
                        "{}{}",
                        m.links,
                        if Some(m.links) == v.chosen {
                            " (chosen)"
                        } else {
                            ""
                        }
                    ),
                    format!("{:.4}", 1e3 * m.rms),
                    format!("{:.1}", m.aic),
                    format!("{:.1}", m.bic),
                    m.cv_rms.map_or("-".into(), |c| format!("{:.4}", 1e3 * c)),
                ]
            })
            .collect();
        h.push_str(&table(
            &["links", "RMS (mm)", "AIC", "BIC", "held-out RMS (mm)"],
            &rows,
        ));
    }
    h.push_str(&format!(
        "<h2>Optimisation trace</h2><p>{} steps (iteration 0: the start values).</p>",
        trace.steps.len()
    ));
    let mut head: Vec<&str> = vec!["iteration", "cost", "RMS (mm)", "lambda"];
    head.extend(trace.names.iter().map(String::as_str));
    let rows: Vec<Vec<String>> = (trace.steps.iter())
        .map(|s| {
            let mut r = vec![
                s.iteration.to_string(),
                format!("{:.6e}", s.cost),
                format!("{:.4}", 1e3 * s.rms),
                format!("{:.1e}", s.lambda),
            ];
            r.extend(s.values.iter().map(|v| g(*v)));
            r
        })
        .collect();
    h.push_str(&table(&head, &rows));
    h.push_str("</body></html>\n");
    h
}

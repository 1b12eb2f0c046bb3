//! `hfm identify --report DIR`: the fit's HTML page and PNGs
//! ([`hfm_plot::fit_report`]), staged in the folder and moved in when whole.

use super::render::Report;
use anyhow::{Context, Result};
use hfm_core::identify::{Fit, Observation};
use hfm_io::temporaries::StagingDir;
use std::path::Path;

/// Write the report of `fit` to `obs` (`report` the JSON document) into
/// `dir` through `staging`; the files written.
pub fn write(
    dir: &Path,
    staging: StagingDir,
    fit: &Fit,
    obs: &[Observation],
    report: &Report,
    command_line: &str,
) -> Result<Vec<String>> {
    let labels: Vec<String> = report.recordings.iter().map(|r| r.file.clone()).collect();
    let validation: Vec<(String, f64)> = (report.validation.iter().flatten())
        .map(|v| (v.file.clone(), v.rms))
        .collect();
    let folds: Vec<(String, f64, f64)> = (report.cross_validation.iter().flatten())
        .map(|f| (f.held_out.clone(), f.rms_held_out, f.fit_rms))
        .collect();
    let (selection, chosen) = match &report.model_selection {
        Some(s) => (s.models.clone(), s.chosen),
        None => (Vec::new(), None),
    };
    let title = format!(
        "hfm identify: {} recording{}",
        obs.len(),
        if obs.len() == 1 { "" } else { "s" }
    );
    let generated_by = format!("hfm {}: {command_line}", report.version);
    let files = hfm_plot::fit_report(&hfm_plot::FitReportView {
        title: &title,
        generated_by: &generated_by,
        recordings: obs,
        labels: &labels,
        fit,
        expected_noise: report.parameters.fit.expected_noise(),
        validation: &validation,
        cross_validation: &folds,
        selection: &selection,
        chosen,
        warnings: &report.warnings,
    })
    .context("drawing the report")?;
    for (name, bytes) in &files {
        std::fs::write(staging.path().join(name), bytes)
            .with_context(|| format!("cannot write {name}"))?;
    }
    for (name, _) in &files {
        std::fs::rename(staging.path().join(name), dir.join(name))
            .with_context(|| format!("cannot move {name} into {}", dir.display()))?;
    }
    drop(staging);
    Ok(files
        .into_iter()
        .map(|(n, _)| dir.join(n).display().to_string())
        .collect())
}

//! `hfm identify`: fit the chain's damping (optionally a damping rate, a mass
//! scale, the joint springs) to mocap recordings of known torques (paper Sec.
//! VI), the mocap frame and the torque onsets as nuisance parameters. Flags
//! ([`args`], [`inputs`]) -> [`hfm_core::identify::FitSpec`] and the
//! recordings (hfm-io) -> [`hfm_core::identify::identify`] -> the report
//! ([`render`]).

mod args;
mod html;
mod inputs;
mod render;
mod validate;

pub use args::IdentifyArgs;

use crate::args::num;
use crate::common;
use crate::exit::{usage, Infeasible, UsageError};
use anyhow::{Context, Result};
use args::DEFAULT_MARKER;
use hfm_core::identify::report::{self, Correlation, Fitted};
use hfm_core::identify::{identify, FAIL_RATIO};
use hfm_io::calibration::calibration_toml;
use hfm_io::fitted::{fitted_scenario_toml, FittedScenario};
use hfm_io::recording::{base_frame, observe, Observed};
use inputs::{base_labels, check_fit_flags, fixed_frame, observe_error, spec, torque_sources};
use render::{FitParams, FrameGuessJson, Parameters, Report, StartJson};
use std::io::Write;
use std::time::Instant;

/// Run the subcommand.
pub fn run(a: &IdentifyArgs) -> Result<()> {
    let setup = common::setup(&a.chain, &a.solver)?;
    if a.fitted.fit_stiffness && setup.chain.springs().is_none() {
        return Err(usage(
            "--fit-stiffness: give the start values with --stiffness (N m/rad)",
        ));
    }
    if let Some(r) = a.reading.rate.filter(|r| !(r.is_finite() && *r > 0.0)) {
        return Err(UsageError(format!(
            "--rate {}: must be positive and finite (Hz)",
            num(r)
        ))
        .into());
    }
    if let Some(w) = setup.start.omega.iter().find(|w| **w != 0.0) {
        return Err(UsageError(format!(
            "--omega0: a recording starts at rest, got {} rad/s",
            num(*w)
        ))
        .into());
    }
    if a.fitted.max_iterations == Some(0) {
        // The library takes 0 (evaluate the start values); a user means a fit.
        return Err(UsageError("--max-iterations 0: must be at least 1".into()).into());
    }
    let torques = torque_sources(a)?;
    let fixed = fixed_frame(a)?;
    let labels = base_labels(a)?;
    // Checked before any file is read; the base plate's guess comes later.
    let mut spec = spec(a, &setup, fixed)?;
    common::check_outputs(
        a.json,
        &[
            ("--scenario-out", a.scenario_out.as_ref()),
            ("--calibration-out", a.calibration_out.as_ref()),
            ("--overlay", a.overlay.as_ref()),
        ],
    )?;

    let report_dir = (a.report.as_ref())
        .map(|d| common::folder("--report", d))
        .transpose()?;
    let marker = a.reading.marker.as_deref().unwrap_or(DEFAULT_MARKER);
    let csv = a.reading.csv_options();
    let recs: Vec<Observed> = a
        .recordings
        .iter()
        .zip(&torques)
        .map(|(p, t)| observe(p, &csv, marker, t).map_err(observe_error))
        .collect::<Result<_>>()?;
    let held = validate::held_out(a, marker)?;
    let candidates = validate::candidates(a)?;
    if a.validation.cross_validate && recs.len() < 2 {
        return Err(usage(
            "--cross-validate leaves one recording out at a time: give two recordings or more",
        ));
    }
    let obs: Vec<_> = recs.iter().map(|r| r.observation.clone()).collect();
    check_fit_flags(a, &setup.chain, &obs, &spec)?;
    let guess = match (&fixed, &labels) {
        (Some(f), _) => Some(*f),
        (None, Some(l)) => Some(base_frame(&recs[0], &a.recordings[0], l).map_err(observe_error)?),
        (None, None) => None,
    };
    let frame_guess = FrameGuessJson::of(guess, fixed.is_some(), labels.as_ref());
    spec.frame = guess;
    let scenario_out = common::open(a.scenario_out.as_ref())?;
    let calibration_out = common::open(a.calibration_out.as_ref())?;
    let overlay = common::open(a.overlay.as_ref())?;

    let clock = Instant::now();
    let pb = common::spinner(&format!("fitting {} recording(s)", recs.len()));
    let fit = identify(&setup.chain, &setup.start, &obs, &spec);
    pb.finish_and_clear();
    let fit = fit.context("the fit failed")?;
    let validation = validate::predictions(&fit, &setup.start, &held, &spec)?;
    let cross_validation = validate::folds(a, &setup.chain, &setup.start, &obs, &spec)?;
    let model_selection = validate::selection(a, candidates, &setup.chain, &obs, &spec)?;
    let wall = clock.elapsed().as_secs_f64();

    let planes = recs
        .iter()
        .map(|r| (r.summary.file.as_str(), r.summary.z_span));
    let warnings = report::warnings(&fit, planes, setup.chain.reach());
    let noise = spec.expected_noise;
    let failed = fit.failed(noise);
    let estimates = report::estimates(&fit);
    let mut written = (None, None, None);
    if !failed {
        let text = fitted_scenario_toml(&FittedScenario {
            base: &setup.scenario,
            fit: &fit,
            recordings: &recs,
            estimates: &estimates,
            damping_rate: a.fitted.fit_damping_rate,
            version: common::VERSION,
        });
        common::commit(scenario_out, |w| w.write_all(text.as_bytes()))?;
        let note = format!(
            "Mocap frame fitted by `hfm identify` (hfm {}) to {}:\nresidual RMS {:.4} mm per axis.",
            common::VERSION,
            recs.iter()
                .map(|r| r.summary.file.as_str())
                .collect::<Vec<_>>()
                .join(", "),
            1e3 * fit.rms
        );
        let cal = calibration_toml(&fit.frame, &note);
        common::commit(calibration_out, |w| w.write_all(cal.as_bytes()))?;
        common::commit(overlay, |w| {
            hfm_io::tables::overlay::write_overlay(w, &obs, &fit)
        })?;
        let name = |o: &Option<hfm_io::OutputTarget>| o.as_ref().map(ToString::to_string);
        written = (
            name(&a.scenario_out),
            name(&a.overlay),
            name(&a.calibration_out),
        );
    }
    let report = Report {
        version: common::VERSION,
        command: "identify",
        recordings: recs.iter().map(|r| r.summary.clone()).collect(),
        parameters: Parameters {
            model: common::ModelJson::of(&setup.scenario),
            start: StartJson {
                theta0: setup.start.theta.clone(),
                omega0: setup.start.omega.clone(),
            },
            fit: FitParams::of(a, &spec, frame_guess),
        },
        correlation: Correlation::of(&fit),
        estimates,
        confidence: fit.confidence,
        unidentified: fit.unidentified.clone(),
        validation,
        cross_validation,
        model_selection,
        fitted: Fitted::of(&fit),
        robust: fit.robust.clone(),
        trace: report::TraceReport::of(&fit),
        rms: fit.rms,
        rms_per_recording: fit.rms_per_recording.clone(),
        rms_over_noise: fit.rms / noise,
        autocorrelation: fit.autocorrelation.clone(),
        iterations: fit.iterations,
        converged: fit.converged,
        failed,
        warnings,
        scenario_out: written.0,
        overlay: written.1,
        calibration_out: written.2,
        report: None,
        wall_time: wall,
    };
    let mut report = report;
    if let (false, Some(staging), Some(dir)) = (failed, report_dir, a.report.as_ref()) {
        let line: Vec<String> = std::env::args().skip(1).collect();
        report.report = Some(html::write(
            dir,
            staging,
            &fit,
            &obs,
            &report,
            &format!("hfm {}", line.join(" ")),
        )?);
    }
    if a.json {
        common::print_json(&report)?;
    }
    if failed {
        return Err(Infeasible(format!(
            "the fit failed: it did not converge in {} iterations and the residual RMS {:.3} mm \
             is {:.1} times --expected-noise {} m (more than {}): check the torques, the number \
             of links, --theta0 and --marker, or raise --max-iterations",
            fit.iterations,
            1e3 * fit.rms,
            fit.rms / noise,
            num(noise),
            num(FAIL_RATIO)
        ))
        .into());
    }
    if !a.json {
        common::eprint(&render::human(&report));
    }
    for w in &report.warnings {
        common::eprint(&format!("warning: {w}\n"));
    }
    Ok(())
}

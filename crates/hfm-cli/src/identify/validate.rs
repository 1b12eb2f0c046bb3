//! `hfm identify --validate FILE --validate-torque T` and
//! `--cross-validate`: the prediction error on recordings the fit did not
//! use ([`hfm_core::identify::validation`]); `--select-links`: how many
//! links the recordings support ([`hfm_core::identify::selection`]).

use super::{observe_error, IdentifyArgs};
use crate::args::{list, List};
use crate::exit::UsageError;
use anyhow::{Context, Result};
use hfm_core::identify::validation::{cross_validate, predict, Fold};
use hfm_core::identify::{Fit, FitSpec, Observation};
use hfm_core::{Chain, State};
use hfm_io::recording::{observe, TorqueSource};
use serde::Serialize;

/// A held-out recording's prediction.
#[derive(Debug, Clone, Serialize)]
pub struct PredictionJson {
    pub file: String,
    /// RMS of its residuals per axis, m.
    pub rms: f64,
    /// Its fitted onset, s.
    pub onset: f64,
}

/// One fold of the leave-one-out cross-validation.
#[derive(Debug, Clone, Serialize)]
pub struct FoldJson {
    /// The recording left out.
    pub held_out: String,
    /// Its prediction error (RMS per axis), m.
    pub rms_held_out: f64,
    /// The residual RMS of the fit to the others, m.
    pub fit_rms: f64,
    /// The estimates of that fit.
    pub estimates: Vec<(String, f64)>,
}

/// The held-out recordings of `--validate`, read before any fit.
pub fn held_out(a: &IdentifyArgs, marker: &str) -> Result<Vec<(String, Observation)>> {
    if a.validation.validate.is_empty() {
        if a.validation.validate_torque.is_some() {
            return Err(UsageError("--validate-torque without --validate FILE".into()).into());
        }
        return Ok(Vec::new());
    }
    let n = a.validation.validate.len();
    let sources: Vec<TorqueSource> =
        match (&a.validation.validate_torque, &a.reading.torque_column) {
            (Some(List(t)), _) if t.len() == 1 || t.len() == n => (0..n)
                .map(|i| TorqueSource::Constant(if t.len() == 1 { t[0] } else { t[i] }))
                .collect(),
            (Some(List(t)), _) => {
                return Err(UsageError(format!(
                    "--validate-torque {}: give one torque for all held-out recordings or one per \
                 recording ({n})",
                    list(t)
                ))
                .into())
            }
            (None, Some(col)) => vec![TorqueSource::Column(col.clone()); n],
            // Rig records: their own commands.
            (None, None) if a.reading.torque.is_none() => vec![TorqueSource::Recorded; n],
            (None, None) => return Err(UsageError(
                "--validate: give the held-out recordings' torques with --validate-torque T[,T..] \
                 (N m)"
                    .into(),
            )
            .into()),
        };
    if let Some(TorqueSource::Constant(v)) =
        (sources.iter()).find(|s| matches!(s, TorqueSource::Constant(v) if !v.is_finite()))
    {
        return Err(UsageError(format!("--validate-torque: {v} N m is not finite")).into());
    }
    let csv = a.reading.csv_options();
    (a.validation.validate.iter().zip(&sources))
        .map(|(p, t)| {
            let o = observe(p, &csv, marker, t).map_err(observe_error)?;
            Ok((p.display().to_string(), o.observation))
        })
        .collect()
}

/// The predictions of the held-out recordings by `fit`.
pub fn predictions(
    fit: &Fit,
    start: &State,
    held: &[(String, Observation)],
    spec: &FitSpec,
) -> Result<Option<Vec<PredictionJson>>> {
    if held.is_empty() {
        return Ok(None);
    }
    let obs: Vec<Observation> = held.iter().map(|(_, o)| o.clone()).collect();
    let p = predict(fit, start, &obs, spec).context("predicting the held-out recordings")?;
    Ok(Some(
        (held.iter().zip(p))
            .map(|((file, _), p)| PredictionJson {
                file: file.clone(),
                rms: p.rms,
                onset: p.onset,
            })
            .collect(),
    ))
}

/// Leave-one-out cross-validation over the fitted recordings, if asked for.
pub fn folds(
    a: &IdentifyArgs,
    nominal: &Chain,
    start: &State,
    obs: &[Observation],
    spec: &FitSpec,
) -> Result<Option<Vec<FoldJson>>> {
    if !a.validation.cross_validate {
        return Ok(None);
    }
    let pb = crate::common::spinner("cross-validating: one fit per recording left out");
    let folds = cross_validate(nominal, start, obs, spec);
    pb.finish_and_clear();
    let folds: Vec<Fold> = folds.context("cross-validating the fit")?;
    Ok(Some(
        (folds.into_iter())
            .map(|f| FoldJson {
                held_out: a.recordings[f.held_out.recording].display().to_string(),
                rms_held_out: f.held_out.rms,
                fit_rms: f.fit_rms,
                estimates: f.estimates,
            })
            .collect(),
    ))
}

/// The numbers of links of `--select-links`, checked before any fit.
pub fn candidates(a: &IdentifyArgs) -> Result<Option<Vec<usize>>> {
    let Some(List(v)) = &a.validation.select_links else {
        return Ok(None);
    };
    match v
        .iter()
        .find(|n| !(n.fract() == 0.0 && (1.0..=100.0).contains(*n)))
    {
        Some(n) => Err(UsageError(format!(
            "--select-links {}: {} is not a number of links in 1..=100",
            list(v),
            crate::args::num(*n)
        ))
        .into()),
        None => Ok(Some(v.iter().map(|&n| n as usize).collect())),
    }
}

/// The model selection's report.
#[derive(Debug, Clone, Serialize)]
pub struct SelectionJson {
    /// Each candidate.
    pub models: Vec<hfm_core::identify::selection::LinkModel>,
    /// The number of links with the smallest BIC.
    pub chosen: Option<usize>,
    /// How the chain was split.
    pub split: hfm_core::identify::selection::Split,
}

/// Fit every candidate number of links.
pub fn selection(
    a: &IdentifyArgs,
    candidates: Option<Vec<usize>>,
    nominal: &Chain,
    obs: &[Observation],
    spec: &FitSpec,
) -> Result<Option<SelectionJson>> {
    use hfm_core::identify::selection::{select_split, Split};
    let Some(c) = candidates else {
        return Ok(None);
    };
    let split = match a.validation.split {
        Some(super::args::SplitArg::Rope) => Split::Rope,
        _ => Split::Equal,
    };
    let pb = crate::common::spinner("fitting each candidate number of links");
    let models = select_split(nominal, obs, spec, &c, split);
    pb.finish_and_clear();
    let models = models.context("fitting the candidate numbers of links")?;
    let chosen = hfm_core::identify::selection::chosen(&models).map(|m| m.links);
    Ok(Some(SelectionJson {
        models,
        chosen,
        split,
    }))
}

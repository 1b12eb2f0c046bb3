//! Validation of a fit on recordings it did not use: held-out recordings
//! (`hfm identify --validate`) and leave-one-recording-out
//! cross-validation (`--cross-validate`).
//!
//! A held-out recording is predicted by the fitted chain in the fitted
//! mocap frame; only its own nuisance parameter, the torque onset, is
//! fitted to it (it is not known before the recording is seen; with the
//! onset fixed, the first sample time). The prediction error is the RMS of
//! its residuals per axis, m, to compare with the fit's own RMS: a model
//! that generalizes predicts held-out data about as well as it fits.

use super::{identify, DampingFit, Fit, FitSpec, Observation};
use crate::error::{Error, Result};
use crate::model::Chain;
use crate::state::State;

/// The prediction of one held-out recording.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Prediction {
    /// Index of the recording (in the held-out set, or in the fitted set
    /// for cross-validation).
    pub recording: usize,
    /// RMS of the residuals per axis, m.
    pub rms: f64,
    /// Its fitted onset, s.
    pub onset: f64,
}

/// One fold of leave-one-recording-out cross-validation.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Fold {
    /// The recording left out and its prediction by the fit to the others.
    pub held_out: Prediction,
    /// The residual RMS of the fit to the others, m.
    pub fit_rms: f64,
    /// The estimates of that fit (name, value).
    pub estimates: Vec<(String, f64)>,
}

/// Predict the held-out recordings `held_out` by the fitted chain `fit.chain`
/// in the fit's frame, fitting only each recording's onset (if
/// `spec.fit_onset`); `start` is the recordings' start.
pub fn predict(
    fit: &Fit,
    start: &State,
    held_out: &[Observation],
    spec: &FitSpec,
) -> Result<Vec<Prediction>> {
    let fixed = FitSpec {
        damping: DampingFit::Fixed,
        damping_rate: false,
        mass_scale: false,
        stiffness: false,
        fit_frame: false,
        frame: Some(fit.frame),
        delay: fit.delay,
        fit_delay: false,
        profile: false,
        // The held-out recording's own onsets are not the fit's.
        bounds: Vec::new(),
        ..spec.clone()
    };
    (held_out.iter().enumerate())
        .map(|(i, obs)| {
            let one = std::slice::from_ref(obs);
            let f = identify(&fit.chain, start, one, &fixed)?;
            Ok(Prediction {
                recording: i,
                rms: f.rms,
                onset: f.onsets[0],
            })
        })
        .collect()
}

/// Leave-one-recording-out cross-validation: for each recording, the fit
/// (`spec`, from `nominal`) to the others and its prediction of it. Needs
/// at least two recordings.
pub fn cross_validate(
    nominal: &Chain,
    start: &State,
    recs: &[Observation],
    spec: &FitSpec,
) -> Result<Vec<Fold>> {
    if recs.len() < 2 {
        return Err(Error::InvalidOption {
            field: "cross_validate",
            value: recs.len() as f64,
            requirement: "leave-one-out cross-validation needs at least two recordings",
        });
    }
    let fold = |k: usize| -> Result<Fold> {
        let others: Vec<Observation> = (recs.iter().enumerate())
            .filter(|(i, _)| *i != k)
            .map(|(_, r)| r.clone())
            .collect();
        let fit = identify(
            nominal,
            start,
            &others,
            &super::spec_for(nominal, &others, spec),
        )?;
        let mut p = predict(&fit, start, std::slice::from_ref(&recs[k]), spec)?;
        p[0].recording = k;
        Ok(Fold {
            held_out: p.remove(0),
            fit_rms: fit.rms,
            estimates: (fit.estimates.iter())
                .map(|e| (e.name.clone(), e.value))
                .collect(),
        })
    };
    // The folds on all cores (each fit is sequential).
    #[cfg(feature = "parallel")]
    {
        use rayon::prelude::*;
        (0..recs.len()).into_par_iter().map(fold).collect()
    }
    #[cfg(not(feature = "parallel"))]
    {
        (0..recs.len()).map(fold).collect()
    }
}

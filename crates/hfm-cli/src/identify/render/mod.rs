//! The report of `hfm identify`: its JSON document (here) and its human
//! summary ([`human()`]).

use super::args::{FitArg, IdentifyArgs};
use crate::common::ModelJson;
use hfm_core::frame::FrameTransform;
use hfm_core::identify::report::{Correlation, EstimateReport, Fitted};
use hfm_core::identify::{FitSpec, FAIL_RATIO};
use hfm_io::recording::RecordingSummary;
use serde::Serialize;

mod human;

pub use human::human;

#[derive(Debug, Clone, Serialize)]
pub struct FrameGuessJson {
    /// `grid` (the core's search), `base-markers` or `fixed`.
    source: &'static str,
    rotation_deg: Option<f64>,
    x: Option<f64>,
    y: Option<f64>,
    base_markers: Option<Vec<String>>,
}

impl FrameGuessJson {
    pub fn of(guess: Option<FrameTransform>, fixed: bool, labels: Option<&[String; 3]>) -> Self {
        let source = match (guess, fixed) {
            (None, _) => "grid",
            (Some(_), true) => "fixed",
            (Some(_), false) => "base-markers",
        };
        Self {
            source,
            rotation_deg: guess.map(|g| g.rotation.to_degrees()),
            x: guess.map(|g| g.offset[0]),
            y: guess.map(|g| g.offset[1]),
            base_markers: labels.filter(|_| !fixed).map(|l| l.to_vec()),
        }
    }
}

#[derive(Debug, Clone, Serialize)]
pub struct FitParams {
    damping: &'static str,
    damping_rate: bool,
    mass_scale: bool,
    stiffness: bool,
    frame: &'static str,
    frame_guess: FrameGuessJson,
    onsets: &'static str,
    expected_noise: f64,
    max_iterations: usize,
    fail_ratio: f64,
    delay: f64,
    fit_delay: bool,
    bounds: Vec<hfm_core::identify::Bound>,
    loss: hfm_core::identify::Loss,
    huber_threshold: Option<f64>,
    profile: bool,
}

impl FitParams {
    /// The expected marker noise per axis, m.
    pub fn expected_noise(&self) -> f64 {
        self.expected_noise
    }

    pub fn of(a: &IdentifyArgs, spec: &FitSpec, frame_guess: FrameGuessJson) -> Self {
        Self {
            damping: match a.fitted.fit.unwrap_or(FitArg::Damping) {
                FitArg::Damping => "common",
                FitArg::DampingPerJoint => "per-joint",
            },
            damping_rate: spec.damping_rate,
            mass_scale: spec.mass_scale,
            stiffness: spec.stiffness,
            frame: if spec.fit_frame { "fitted" } else { "fixed" },
            frame_guess,
            onsets: if a.fitted.fix_onset {
                "fixed"
            } else if a.reading.torque_column.is_some() {
                "torque-column"
            } else if a.reading.torque.is_none() {
                "recorded-commands"
            } else {
                "fitted"
            },
            expected_noise: spec.expected_noise,
            max_iterations: spec.max_iterations,
            fail_ratio: FAIL_RATIO,
            delay: spec.delay,
            fit_delay: spec.fit_delay,
            bounds: spec.bounds.clone(),
            loss: spec.loss,
            huber_threshold: (spec.loss == hfm_core::identify::Loss::Huber)
                .then_some(spec.huber_threshold),
            profile: spec.profile,
        }
    }
}

#[derive(Debug, Clone, Serialize)]
pub struct StartJson {
    pub theta0: Vec<f64>,
    pub omega0: Vec<f64>,
}

#[derive(Debug, Clone, Serialize)]
pub struct Parameters {
    /// The start values and fixed parameters (`[chain]`, `[solver]`).
    #[serde(flatten)]
    pub model: ModelJson,
    pub start: StartJson,
    pub fit: FitParams,
}

#[derive(Debug, Clone, Serialize)]
pub struct Report {
    pub version: &'static str,
    pub command: &'static str,
    pub recordings: Vec<RecordingSummary>,
    pub parameters: Parameters,
    pub estimates: Vec<EstimateReport>,
    /// The level of the estimates' intervals.
    pub confidence: f64,
    /// Parameters the recordings do not identify one by one, with the
    /// combinations they fix.
    pub unidentified: Vec<hfm_core::identify::intervals::Unidentified>,
    /// The held-out recordings' prediction errors (`--validate`).
    pub validation: Option<Vec<super::validate::PredictionJson>>,
    /// Leave-one-out cross-validation (`--cross-validate`).
    pub cross_validation: Option<Vec<super::validate::FoldJson>>,
    /// How many links the recordings support (`--select-links`).
    pub model_selection: Option<super::validate::SelectionJson>,
    pub correlation: Correlation,
    pub fitted: Fitted,
    /// The robust fit's scale, threshold and outliers (`--loss huber`).
    pub robust: Option<hfm_core::identify::robust::Robust>,
    /// The iterations of the fit.
    pub trace: hfm_core::identify::report::TraceReport,
    /// m, per axis.
    pub rms: f64,
    pub rms_per_recording: Vec<f64>,
    pub rms_over_noise: f64,
    pub autocorrelation: Vec<f64>,
    pub iterations: usize,
    pub converged: bool,
    /// Whether the fit failed (exit 3): not converged and RMS above
    /// `fail_ratio` times the expected noise.
    pub failed: bool,
    pub warnings: Vec<String>,
    pub scenario_out: Option<String>,
    pub overlay: Option<String>,
    pub calibration_out: Option<String>,
    /// The files of `--report DIR`.
    pub report: Option<Vec<String>>,
    pub wall_time: f64,
}

//! `identify`: the fit of `hfm identify` on the same spec ([`FitSpec`]), the
//! same recordings (files read by hfm-io as the CLI reads them, or arrays)
//! and the same reported figures ([`hfm_core::identify::report`]).

use crate::files::io_err;
use crate::{py_err, to_py, Chain};
use hfm_core::frame::FrameTransform;
use hfm_core::identify::report::{self, Correlation, Fitted};
use hfm_core::identify::{
    identify as core_identify, Bound as FitBound, DampingFit, FitSpec, Loss, Observation,
    TorqueInput,
};
use hfm_core::identify::{selection, validation};
use hfm_core::State;
use hfm_io::recording::{base_frame, observe, Observed, TorqueSource};
use hfm_io::CsvOptions;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::path::PathBuf;

/// A recording as given: a file, or `(t, x, y)` sequences.
#[derive(FromPyObject)]
pub enum RecordingArg {
    /// A CSV or C3D file.
    File(PathBuf),
    /// Times (s) and marker positions (m, NaN = missing).
    Arrays(Vec<f64>, Vec<f64>, Vec<f64>),
}

/// A recording with its constant torque (N m), or `None` for a rig record
/// (`hfm rig run --record`: its own commands).
fn observation(
    rec: RecordingArg,
    torque: Option<f64>,
    marker: &str,
) -> PyResult<(Observation, Option<Observed>)> {
    match rec {
        RecordingArg::File(path) => {
            let source = torque.map_or(TorqueSource::Recorded, TorqueSource::Constant);
            let o = observe(&path, &CsvOptions::default(), marker, &source).map_err(io_err)?;
            Ok((o.observation.clone(), Some(o)))
        }
        RecordingArg::Arrays(t, x, y) => {
            if x.len() != t.len() || y.len() != t.len() {
                return Err(PyValueError::new_err(format!(
                    "recording: t, x, y have {}, {}, {} samples",
                    t.len(),
                    x.len(),
                    y.len()
                )));
            }
            let xy = x.iter().zip(&y).map(|(a, b)| [*a, *b]).collect();
            let torque = TorqueInput::Constant(torque.ok_or_else(|| {
                PyValueError::new_err("torques: a (t, x, y) recording needs its torque")
            })?);
            Ok((Observation { t, xy, torque }, None))
        }
    }
}

/// Fit the damping (one factor, or per joint), optionally a damping rate, a
/// mass scale and the joint springs' stiffness (`fit_stiffness`: a common
/// scale on the chain's springs), the mocap frame and the torque onsets to recordings (CSV/C3D
/// files read as `hfm identify` reads them, or `(t, x, y)` sequences in s and m,
/// NaN = missing), each with its constant torque (N m; one for all or one per
/// recording); `rtol`, `atol`, `method` are the simulations' solver (the CLI's
/// `--rtol`, `--atol`, `--method`). `None` keeps the CLI's default. The result has the figures of
/// `hfm identify --json`: `estimates` (name, value, std_error, interval (of
/// level `confidence`, default 0.95), identified, unit; the frame rotation in
/// deg), `confidence`, `unidentified`, `validation` (the held-out
/// recordings `validate` with `validate_torques`: recording, rms, onset),
/// `cross_validation` (`cross_validate=True`: per fold the held-out
/// prediction, fit_rms, estimates), `model_selection` (`select_links=[2,
/// 3, ..]`: models, chosen), `correlation`, `fitted`, `rms`, `rms_per_recording`,
/// `rms_over_noise`, `autocorrelation`, `iterations`, `converged`, `failed`,
/// `warnings`, `recordings` (the files' summaries), and `damping` per joint.
/// `split="rope"` splits the chain as a rope for `select_links` (the CLI's
/// `--split rope`). `torques=None`: the recordings are rig records (`hfm rig run --record`)
/// with their recorded commands (no onsets; fit the `delay`).
/// The measurement model as the CLI's flags: `delay` (s, given or the start
/// value) and `fit_delay`, `bounds={"damping": (lo, hi), ..}` (the
/// estimates' names and units, `frame_rotation_deg` in deg), `loss`
/// (`"squares"` or `"huber"`, with `huber_threshold` in robust standard
/// deviations; the result's `robust` has the scale and the outliers) and
/// `profile=True` (profile-likelihood intervals of the damping, each
/// estimate's `profile`); `trace` is the optimisation's iterations.
#[pyfunction]
#[pyo3(signature = (chain, recordings, torques=None, per_joint=false, fit_frame=true, fit_onset=true,
                    expected_noise=None, max_iterations=None, fit_damping_rate=false,
                    fit_mass_scale=false, marker=None, base_markers=None, fix_frame=None,
                    fit_stiffness=false, confidence=None, rtol=None, atol=None,
                    method="auto", validate=None, validate_torques=None,
                    cross_validate=false, select_links=None, delay=None, fit_delay=false,
                    bounds=None, loss="squares", huber_threshold=None, profile=false,
                    split="equal"))]
#[allow(clippy::too_many_arguments)]
pub fn identify<'py>(
    py: Python<'py>,
    chain: &Chain,
    recordings: Vec<RecordingArg>,
    torques: Option<Vec<f64>>,
    per_joint: bool,
    fit_frame: bool,
    fit_onset: bool,
    expected_noise: Option<f64>,
    max_iterations: Option<usize>,
    fit_damping_rate: bool,
    fit_mass_scale: bool,
    marker: Option<String>,
    base_markers: Option<[String; 3]>,
    fix_frame: Option<(f64, f64, f64)>,
    fit_stiffness: bool,
    confidence: Option<f64>,
    rtol: Option<f64>,
    atol: Option<f64>,
    method: &str,
    validate: Option<Vec<RecordingArg>>,
    validate_torques: Option<Vec<f64>>,
    cross_validate: bool,
    select_links: Option<Vec<usize>>,
    delay: Option<f64>,
    fit_delay: bool,
    bounds: Option<std::collections::BTreeMap<String, (f64, f64)>>,
    loss: &str,
    huber_threshold: Option<f64>,
    profile: bool,
    split: &str,
) -> PyResult<Bound<'py, PyDict>> {
    let split = match split {
        "equal" => selection::Split::Equal,
        "rope" => selection::Split::Rope,
        other => {
            return Err(PyValueError::new_err(format!(
                "split: '{other}' is not equal or rope"
            )))
        }
    };
    let n = recordings.len();
    // None: rig records, each with its recorded commands.
    let torques: Vec<Option<f64>> = match torques {
        None => vec![None],
        Some(t) => t.into_iter().map(Some).collect(),
    };
    if torques.len() != n && torques.len() != 1 {
        return Err(PyValueError::new_err(format!(
            "torques: {} values for {n} recordings (give one for all or one per recording)",
            torques.len()
        )));
    }
    let marker = marker
        .as_deref()
        .unwrap_or(hfm_io::recording::observe::DEFAULT_MARKER);
    let mut obs = Vec::with_capacity(n);
    let mut files = Vec::new();
    for (i, rec) in recordings.into_iter().enumerate() {
        let tau = torques[if torques.len() == 1 { 0 } else { i }];
        let (o, file) = observation(rec, tau, marker)?;
        obs.push(o);
        files.extend(file);
    }
    // Held-out recordings, each with its torque (one for all or one each).
    let held: Vec<Observation> = match (validate, validate_torques) {
        (None, None) => Vec::new(),
        (Some(v), Some(t)) if t.len() == 1 || t.len() == v.len() => (v.into_iter().enumerate())
            .map(|(i, r)| {
                let tau = t[if t.len() == 1 { 0 } else { i }];
                Ok(observation(r, Some(tau), marker)?.0)
            })
            .collect::<PyResult<_>>()?,
        (Some(v), Some(t)) => {
            return Err(PyValueError::new_err(format!(
                "validate_torques: {} values for {} held-out recordings",
                t.len(),
                v.len()
            )))
        }
        // Rig records: their own commands.
        (Some(v), None) if torques == [None] => (v.into_iter())
            .map(|r| Ok(observation(r, None, marker)?.0))
            .collect::<PyResult<_>>()?,
        (Some(_), None) => {
            return Err(PyValueError::new_err(
                "validate: give the held-out recordings' torques (validate_torques, N m)",
            ))
        }
        (None, Some(_)) => {
            return Err(PyValueError::new_err(
                "validate_torques without validate recordings",
            ))
        }
    };
    let fixed = match (fix_frame, fit_frame) {
        (Some((deg, ox, oy)), _) => Some(FrameTransform::new(deg.to_radians(), [ox, oy])),
        (None, false) => Some(FrameTransform::IDENTITY),
        (None, true) => None,
    };
    let guess = match (&fixed, &base_markers, files.first()) {
        (Some(f), _, _) => Some(*f),
        (None, Some(labels), Some(first)) => {
            let path = PathBuf::from(&first.summary.file);
            Some(base_frame(first, &path, labels).map_err(io_err)?)
        }
        (None, Some(_), None) => {
            return Err(PyValueError::new_err(
                "base_markers: the first recording must be a file",
            ))
        }
        (None, None, _) => None,
    };
    let d = FitSpec::default();
    let spec = FitSpec {
        damping: if per_joint {
            DampingFit::PerJoint
        } else {
            DampingFit::Common
        },
        damping_rate: fit_damping_rate,
        mass_scale: fit_mass_scale,
        stiffness: fit_stiffness,
        fit_frame: fixed.is_none(),
        frame: guess,
        // A rig record's commands carry their times: no onsets.
        fit_onset: fit_onset && torques != [None],
        expected_noise: expected_noise.unwrap_or(d.expected_noise),
        max_iterations: max_iterations.unwrap_or(d.max_iterations),
        confidence: confidence.unwrap_or(d.confidence),
        solver: crate::solver_options(rtol, atol, method)?,
        delay: delay.unwrap_or(d.delay),
        fit_delay,
        bounds: (bounds.unwrap_or_default().into_iter())
            .map(|(name, (lower, upper))| match name.as_str() {
                // As the estimates name it: in degrees.
                "frame_rotation_deg" => FitBound {
                    name: "frame_rotation".into(),
                    lower: lower.to_radians(),
                    upper: upper.to_radians(),
                },
                _ => FitBound { name, lower, upper },
            })
            .collect(),
        loss: match loss {
            "squares" => Loss::Squares,
            "huber" => Loss::Huber,
            other => {
                return Err(PyValueError::new_err(format!(
                    "loss: '{other}' is not squares or huber"
                )))
            }
        },
        huber_threshold: huber_threshold.unwrap_or(d.huber_threshold),
        profile,
    };
    chain.free_only("identify")?;
    let c = &chain.chain;
    let start = State::straight(c.links(), 0.0);
    let fit = py
        .detach(|| core_identify(c, &start, &obs, &spec))
        .map_err(py_err)?;
    let validation = (!held.is_empty())
        .then(|| py.detach(|| validation::predict(&fit, &start, &held, &spec)))
        .transpose()
        .map_err(py_err)?;
    let folds = cross_validate
        .then(|| py.detach(|| validation::cross_validate(c, &start, &obs, &spec)))
        .transpose()
        .map_err(py_err)?;
    let models = (select_links.as_deref())
        .map(|n| py.detach(|| selection::select_split(c, &obs, &spec, n, split)))
        .transpose()
        .map_err(py_err)?;
    let planes = files
        .iter()
        .map(|f| (f.summary.file.as_str(), f.summary.z_span));
    let warnings = report::warnings(&fit, planes, c.reach());
    let out = PyDict::new(py);
    let summaries: Vec<_> = files.iter().map(|f| f.summary.clone()).collect();
    out.set_item("recordings", to_py(py, &summaries)?)?;
    out.set_item("estimates", to_py(py, &report::estimates(&fit))?)?;
    out.set_item("confidence", fit.confidence)?;
    out.set_item("unidentified", to_py(py, &fit.unidentified)?)?;
    out.set_item("correlation", to_py(py, &Correlation::of(&fit))?)?;
    out.set_item("fitted", to_py(py, &Fitted::of(&fit))?)?;
    out.set_item("damping", fit.chain.damping().to_vec())?;
    out.set_item("rms", fit.rms)?;
    out.set_item("rms_per_recording", fit.rms_per_recording.clone())?;
    out.set_item("rms_over_noise", fit.rms / spec.expected_noise)?;
    out.set_item("autocorrelation", fit.autocorrelation.clone())?;
    out.set_item("iterations", fit.iterations)?;
    out.set_item("converged", fit.converged)?;
    out.set_item("failed", fit.failed(spec.expected_noise))?;
    out.set_item("warnings", warnings)?;
    out.set_item("robust", to_py(py, &fit.robust)?)?;
    out.set_item("trace", to_py(py, &report::TraceReport::of(&fit))?)?;
    out.set_item("validation", to_py(py, &validation)?)?;
    out.set_item("cross_validation", to_py(py, &folds)?)?;
    let chosen = models
        .as_deref()
        .and_then(selection::chosen)
        .map(|m| m.links);
    let sel = models.map(|m| serde_json::json!({ "models": m, "chosen": chosen, "split": split }));
    out.set_item("model_selection", to_py(py, &sel)?)?;
    Ok(out)
}

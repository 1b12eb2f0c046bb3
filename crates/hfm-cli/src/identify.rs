//! `hfm identify`: fit the chain's damping (and optionally a velocity-dependent
//! damping and a mass scale) to motion-capture recordings of known torques
//! (paper Sec. VI), with the mocap frame and the torque onsets as nuisance
//! parameters.

use crate::args::{list, num, parse_list, ChainArgs, List, SolverArgs};
use crate::common::{self, ModelJson};
use crate::exit::{Infeasible, UsageError};
use anyhow::{Context, Result};
use clap::{Args, ValueEnum};
use hfm_core::dynamics::kinematics::tcp;
use hfm_core::identify::report::{self, EstimateReport};
use hfm_core::identify::{identify, DampingFit, Fit, FitSpec, Observation, TorqueInput};
use hfm_io::{CsvOptions, OutputTarget, Recording, Units};
use serde::Serialize;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// Default expected marker noise per axis, m.
pub const DEFAULT_NOISE: f64 = 5e-4;
/// A fit fails (exit 3) when it did not converge and its residual RMS is
/// more than this many times the expected noise.
pub const FAIL_RATIO: f64 = 10.0;
/// Default marker label.
pub const DEFAULT_MARKER: &str = "TCP";
/// A marker whose z spans more than this fraction of the chain's reach gets a
/// warning (z is ignored).
const Z_SPAN_WARN: f64 = 0.1;

/// What to fit of the damping, as `--fit` spells it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum FitArg {
    /// One common factor on the damping of every joint (one value when the
    /// start values are equal)
    Damping,
    /// One damping per joint
    DampingPerJoint,
}

/// Length unit of CSV recordings, as `--units` spells it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum UnitsArg {
    /// Metres
    M,
    /// Millimetres
    Mm,
}

/// Fit the joint damping of the chain to motion-capture recordings of known
/// constant (or recorded) torques, with the mocap frame and each recording's
/// torque onset as nuisance parameters.
///
/// Model of a recording: the chain rests in its start configuration
/// (--theta0, default straight along -y) until the motor switches on at the
/// onset, then the known torque acts. A marker position in the mocap frame is
/// R(psi) p_model(t - onset) + (ox, oy). Only x and y of the marker are used:
/// the rig's plane must be the mocap x-y plane (z is ignored; a z spanning
/// more than 10 % of the reach gets a warning). Missing samples (empty or NaN
/// cells, occluded C3D points) are skipped. The fit is Levenberg-Marquardt;
/// standard errors and correlations come from the Jacobian at the optimum.
/// The chain flags give the start values of the fitted parameters and the
/// fixed ones (lengths, masses unless --fit-mass-scale, N). Units are SI (m,
/// s, N m, N m s/rad) except where a flag or a field says deg or mm.
#[derive(Debug, Clone, Args)]
#[command(
    after_help = "The mocap frame is fitted by default: its start value is \
    the best rotation on a 10 deg grid with the offset solved in closed form, or, with \
    --base-markers, built from the base-plate markers of the first recording: origin = \
    the centroid of their mean positions (so it assumes the markers sit around the motor \
    axis; the fit corrects the rest), rotation = the angle that turns the model's rest TCP \
    (from --theta0) onto the measured rest TCP (the mean of the first 10 valid frames) \
    about that origin. --fix-frame fixes the frame instead. Onsets are fitted per \
    recording (start: shortly before the TCP first moves 1 mm); --fix-onset puts the \
    onset at each recording's first sample. With --torque-column the column gives the \
    onset (its switch-on), so the onsets are not fitted: the torque is held from sample \
    to sample from the first sample on.\n\
    Warnings (poor fit, systematic residuals, no convergence, a tilted plane) are printed \
    as `warning: ...` lines on stderr and listed in the JSON; the exit code stays 0. The \
    fit FAILS, exit 3 with the outputs left as they were, only when it did not converge \
    within --max-iterations AND its residual RMS exceeds 10 times --expected-noise.\n\
    --scenario-out writes the chain with the fitted damping and masses (plus the start, \
    the solver, the first recording's torque and its duration from the onset) as a \
    scenario file for `hfm simulate --scenario`; the frame, the onsets and a fitted \
    damping rate are not part of a scenario and are noted in its comments. --overlay \
    writes recording (index), t (s), x_measured, y_measured, x_fitted, y_fitted (m, mocap \
    frame), residual (m, distance measured-fitted; empty where the marker is missing).\n\
    The scenario file gives the chain (the start values), the start and the solver; its \
    [input] and [run] keys are not used.\n\
    Examples: hfm identify examples/recordings/rig_tau0.05.csv \
    examples/recordings/rig_tau0.08.csv --torque 0.05,0.08; hfm identify run.c3d --torque \
    0.05 --marker TCP --base-markers BASE1,BASE2,BASE3 --json --scenario-out fitted.toml.\n\
    Exit codes: 0 ok (also with warnings), 1 run-time failure, 2 bad input, 3 the fit \
    failed."
)]
pub struct IdentifyArgs {
    /// Recording files: C3D if the extension is .c3d, else CSV (a header row,
    /// then one row per frame; `#` lines are skipped)
    #[arg(value_name = "REC", required = true)]
    pub recordings: Vec<PathBuf>,

    #[command(flatten)]
    pub chain: ChainArgs,

    /// Known constant motor torque of each recording, N m (positive:
    /// counter-clockwise): one value for all or one per recording, in order
    #[arg(long, value_name = "T[,T..]", value_parser = parse_list, allow_hyphen_values = true,
          conflicts_with = "torque_column", required_unless_present = "torque_column",
          help_heading = "Torque")]
    pub torque: Option<List>,

    /// Take each recording's torque (N m, held from sample to sample) from
    /// this column of its CSV file instead; the onsets are then not fitted
    #[arg(long, value_name = "NAME", help_heading = "Torque")]
    pub torque_column: Option<String>,

    #[arg(long, value_name = "NAME", help_heading = "Recordings",
          help = format!("Time column of CSV recordings (s) [default: {}]",
                         CsvOptions::default().time))]
    pub time_column: Option<String>,

    #[arg(
        long,
        value_name = "HZ",
        allow_negative_numbers = true,
        help_heading = "Recordings",
        help = "Frame rate of CSV recordings, Hz: required without a time column, checked \
                  against it otherwise"
    )]
    pub rate: Option<f64>,

    #[arg(long, value_name = "NAME", help_heading = "Recordings",
          help = format!("Marker x column of CSV recordings [default: {}]",
                         CsvOptions::default().x))]
    pub x_column: Option<String>,

    #[arg(long, value_name = "NAME", help_heading = "Recordings",
          help = format!("Marker y column of CSV recordings [default: {}]",
                         CsvOptions::default().y))]
    pub y_column: Option<String>,

    /// Length unit of CSV recordings (C3D files carry their own) [default: m]
    #[arg(long, value_enum, value_name = "UNIT", help_heading = "Recordings")]
    pub units: Option<UnitsArg>,

    #[arg(long, value_name = "LABEL", help_heading = "Recordings",
          help = format!("The chain's tip marker: a C3D point label (Vicon's Subject:LABEL \
                          matches too) or, in a multi-marker CSV, the LABEL of LABEL_x, LABEL_y \
                          columns; the --x-column/--y-column pair is labelled {DEFAULT_MARKER} \
                          [default: {DEFAULT_MARKER}]"))]
    pub marker: Option<String>,

    /// Labels of base-plate markers (e.g. BASE1,BASE2,BASE3) to build the
    /// start value of the fitted frame from (see below)
    #[arg(
        long,
        value_name = "A,B[,C..]",
        value_delimiter = ',',
        conflicts_with = "fix_frame",
        help_heading = "Recordings"
    )]
    pub base_markers: Option<Vec<String>>,

    /// What to fit of the damping [default: damping]
    #[arg(long, value_enum, value_name = "WHAT", help_heading = "Fit")]
    pub fit: Option<FitArg>,

    /// Also fit a common velocity-dependent damping b1 (b = b0 + b1 |dq|,
    /// N m s^2/rad^2)
    #[arg(long, help_heading = "Fit")]
    pub fit_damping_rate: bool,

    /// Also fit a common scale of the link masses
    #[arg(long, help_heading = "Fit")]
    pub fit_mass_scale: bool,

    /// Fix the mocap frame instead of fitting it: rotation in DEGREES
    /// (counter-clockwise, model to mocap), origin of the model (the motor
    /// axis) in the mocap frame, m
    #[arg(long, value_name = "PSI_DEG,OX,OY", value_parser = parse_list,
          allow_hyphen_values = true, help_heading = "Fit")]
    pub fix_frame: Option<List>,

    /// Do not fit the onsets: the torque switches on at each recording's
    /// first sample
    #[arg(long, help_heading = "Fit")]
    pub fix_onset: bool,

    #[arg(long, value_name = "M", allow_negative_numbers = true, help_heading = "Fit",
          help = format!("Expected marker noise per axis, m: the fit warns when the residual \
                          RMS exceeds 3 times it and fails (exit 3) above {} times it without \
                          convergence [default: {}]", num(FAIL_RATIO), num(DEFAULT_NOISE)))]
    pub expected_noise: Option<f64>,

    #[arg(long, value_name = "N", help_heading = "Fit",
          help = format!("Largest number of Levenberg-Marquardt iterations [default: {}]",
                         FitSpec::default().max_iterations))]
    pub max_iterations: Option<usize>,

    /// Write the fitted chain as a scenario file (TOML) for `hfm simulate
    /// --scenario`; `-` is stdout. Replaced only when the fit succeeds
    #[arg(long, value_name = "FILE.toml", help_heading = "Output")]
    pub scenario_out: Option<OutputTarget>,

    /// Write measured and fitted positions as CSV for an overlay plot; `-` is
    /// stdout. Replaced only when the fit succeeds
    #[arg(long, value_name = "FILE.csv", help_heading = "Output")]
    pub overlay: Option<OutputTarget>,

    /// Print the result as one JSON document on stdout (else a table on
    /// stderr)
    #[arg(long, help_heading = "Output")]
    pub json: bool,

    #[command(flatten)]
    pub solver: SolverArgs,
}

/// The torque of a recording, for the JSON.
#[derive(Debug, Clone, Serialize)]
#[serde(tag = "kind", rename_all = "lowercase")]
enum TorqueJson {
    /// N m.
    Constant { value: f64 },
    /// N m, from a CSV column.
    Column { column: String, min: f64, max: f64 },
}

#[derive(Debug, Clone, Serialize)]
struct RecordingJson {
    file: String,
    format: &'static str,
    marker: String,
    frames: usize,
    missing: usize,
    rate: f64,
    t_first: f64,
    duration: f64,
    torque: TorqueJson,
    /// m; z span of the marker's valid frames.
    z_span: f64,
}

#[derive(Debug, Clone, Serialize)]
struct FrameGuessJson {
    /// `grid` (the core's search), `base-markers` or `fixed`.
    source: &'static str,
    rotation_deg: Option<f64>,
    x: Option<f64>,
    y: Option<f64>,
    base_markers: Option<Vec<String>>,
}

#[derive(Debug, Clone, Serialize)]
struct FitParams {
    damping: &'static str,
    damping_rate: bool,
    mass_scale: bool,
    frame: &'static str,
    frame_guess: FrameGuessJson,
    onsets: &'static str,
    expected_noise: f64,
    max_iterations: usize,
    fail_ratio: f64,
}

#[derive(Debug, Clone, Serialize)]
struct StartJson {
    theta0: Vec<f64>,
    omega0: Vec<f64>,
}

#[derive(Debug, Clone, Serialize)]
struct Parameters {
    /// The start values and fixed parameters (`[chain]`, `[solver]`).
    #[serde(flatten)]
    model: ModelJson,
    start: StartJson,
    fit: FitParams,
}

/// One estimate, in the units its `unit` names.

#[derive(Debug, Clone, Serialize)]
struct CorrelationJson {
    names: Vec<String>,
    matrix: Vec<Vec<f64>>,
}

#[derive(Debug, Clone, Serialize)]
struct FrameJson {
    rotation_deg: f64,
    x: f64,
    y: f64,
}

#[derive(Debug, Clone, Serialize)]
struct FittedJson {
    /// N m s/rad per joint.
    damping: Vec<f64>,
    /// N m s^2/rad^2 per joint.
    damping_rate: Vec<f64>,
    /// kg per link.
    masses: Vec<f64>,
    frame: FrameJson,
    /// s per recording.
    onsets: Vec<f64>,
}

#[derive(Debug, Clone, Serialize)]
struct Report {
    version: &'static str,
    command: &'static str,
    recordings: Vec<RecordingJson>,
    parameters: Parameters,
    estimates: Vec<EstimateReport>,
    correlation: CorrelationJson,
    fitted: FittedJson,
    /// m, per axis.
    rms: f64,
    rms_per_recording: Vec<f64>,
    rms_over_noise: f64,
    autocorrelation: Vec<f64>,
    iterations: usize,
    converged: bool,
    /// Whether the fit failed (exit 3): not converged and RMS above
    /// `fail_ratio` times the expected noise.
    failed: bool,
    warnings: Vec<String>,
    scenario_out: Option<String>,
    overlay: Option<String>,
    wall_time: f64,
}

/// One recording, read and checked.
struct Loaded {
    json: RecordingJson,
    obs: Observation,
    rec: Recording,
}

fn csv_options(a: &IdentifyArgs) -> CsvOptions {
    let d = CsvOptions::default();
    CsvOptions {
        time: a.time_column.clone().unwrap_or(d.time),
        rate: a.rate,
        x: a.x_column.clone().unwrap_or(d.x),
        y: a.y_column.clone().unwrap_or(d.y),
        z: d.z,
        torque: a.torque_column.clone(),
        label: DEFAULT_MARKER.into(),
        units: match a.units {
            Some(UnitsArg::Mm) => Units::Millimetres,
            _ => Units::Metres,
        },
        ..d
    }
}

fn is_c3d(path: &Path) -> bool {
    path.extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("c3d"))
}

fn labels(rec: &Recording) -> String {
    rec.labels().collect::<Vec<_>>().join(", ")
}

fn load(a: &IdentifyArgs, path: &Path, index: usize, torques: Option<&[f64]>) -> Result<Loaded> {
    let file = path.display().to_string();
    let c3d = is_c3d(path);
    if c3d && a.torque_column.is_some() {
        return Err(UsageError(format!(
            "{file}: --torque-column needs a CSV recording (a C3D file has no torque column): \
             give --torque"
        ))
        .into());
    }
    let rec = hfm_io::read_recording(path, &csv_options(a))?;
    let label = a.marker.as_deref().unwrap_or(DEFAULT_MARKER);
    let m = rec.marker(label).ok_or_else(|| {
        UsageError(format!(
            "{file}: no marker `{label}` (markers: {}): choose one with --marker",
            labels(&rec)
        ))
    })?;
    let xy: Vec<[f64; 2]> = m.x.iter().zip(&m.y).map(|(&x, &y)| [x, y]).collect();
    let valid = (0..m.len()).filter(|&i| m.is_present(i)).count();
    if valid < 3 {
        return Err(UsageError(format!(
            "{file}: marker `{}` is present in {valid} of {} frames: at least 3 are needed",
            m.label,
            m.len()
        ))
        .into());
    }
    let (torque, tj) = match (torques, &a.torque_column) {
        (Some(t), _) => {
            let v = if t.len() == 1 { t[0] } else { t[index] };
            (TorqueInput::Constant(v), TorqueJson::Constant { value: v })
        }
        (None, Some(col)) => {
            let Some(tau) = &rec.torque else {
                return Err(UsageError(format!("{file}: no torque column `{col}`")).into());
            };
            if let Some(i) = tau.iter().position(|v| v.is_nan()) {
                return Err(UsageError(format!(
                    "{file}: torque column `{col}` is empty at t = {} s (frame {i})",
                    num(rec.t[i])
                ))
                .into());
            }
            let min = tau.iter().copied().fold(f64::INFINITY, f64::min);
            let max = tau.iter().copied().fold(f64::NEG_INFINITY, f64::max);
            (
                TorqueInput::Samples(tau.clone()),
                TorqueJson::Column {
                    column: col.clone(),
                    min,
                    max,
                },
            )
        }
        (None, None) => unreachable!("clap requires --torque or --torque-column"),
    };
    let zs = (0..m.len()).filter_map(|i| m.position(i)).map(|p| p[2]);
    let (zlo, zhi) = zs.fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), z| {
        (lo.min(z), hi.max(z))
    });
    let json = RecordingJson {
        file,
        format: if c3d { "c3d" } else { "csv" },
        marker: m.label.clone(),
        frames: rec.len(),
        missing: m.missing(),
        rate: rec.rate,
        t_first: rec.t[0],
        duration: rec.duration(),
        torque: tj,
        z_span: zhi - zlo,
    };
    Ok(Loaded {
        json,
        obs: Observation {
            t: rec.t.clone(),
            xy,
            torque,
        },
        rec,
    })
}

/// Mean (x, y) of a marker's valid frames, the first `limit` of them.
fn mean_xy(m: &hfm_io::Marker, limit: usize) -> Option<[f64; 2]> {
    let pts: Vec<[f64; 3]> = (0..m.len())
        .filter_map(|i| m.position(i))
        .take(limit)
        .collect();
    if pts.is_empty() {
        return None;
    }
    let n = pts.len() as f64;
    Some([
        pts.iter().map(|p| p[0]).sum::<f64>() / n,
        pts.iter().map(|p| p[1]).sum::<f64>() / n,
    ])
}

/// The start value of the frame from base-plate markers (see the help).
fn frame_from_base(
    first: &Loaded,
    labels_: &[String],
    rest_model: [f64; 2],
    marker: &str,
) -> Result<(f64, f64, f64)> {
    let file = &first.json.file;
    let mut centres = Vec::new();
    for l in labels_ {
        let m = first.rec.marker(l).ok_or_else(|| {
            UsageError(format!(
                "--base-markers: {file} has no marker `{l}` (markers: {})",
                labels(&first.rec)
            ))
        })?;
        centres.push(mean_xy(m, usize::MAX).ok_or_else(|| {
            UsageError(format!(
                "--base-markers: marker `{l}` is missing in every frame of {file}"
            ))
        })?);
    }
    let k = centres.len() as f64;
    let o = [
        centres.iter().map(|c| c[0]).sum::<f64>() / k,
        centres.iter().map(|c| c[1]).sum::<f64>() / k,
    ];
    let tip = first
        .rec
        .marker(marker)
        .and_then(|m| mean_xy(m, 10))
        .unwrap_or(o);
    let psi =
        if rest_model[0].hypot(rest_model[1]) > 0.0 && (tip[0] - o[0]).hypot(tip[1] - o[1]) > 0.0 {
            let a = (tip[1] - o[1]).atan2(tip[0] - o[0]) - rest_model[1].atan2(rest_model[0]);
            // Wrap into (-pi, pi].
            (a + std::f64::consts::PI).rem_euclid(std::f64::consts::TAU) - std::f64::consts::PI
        } else {
            0.0
        };
    Ok((psi, o[0], o[1]))
}

/// Run the subcommand.
pub fn run(a: &IdentifyArgs) -> Result<()> {
    let setup = common::setup(&a.chain, &a.solver)?;
    if let Some(w) = setup.start.omega.iter().find(|w| **w != 0.0) {
        return Err(UsageError(format!(
            "--omega0: a recording starts at rest, got {} rad/s",
            num(*w)
        ))
        .into());
    }
    let n_rec = a.recordings.len();
    let torques = match &a.torque {
        Some(List(t)) => {
            if t.len() != 1 && t.len() != n_rec {
                return Err(UsageError(format!(
                    "--torque {}: give one torque for all recordings or one per recording \
                     ({n_rec})",
                    list(t)
                ))
                .into());
            }
            if let Some(v) = t.iter().find(|v| !v.is_finite()) {
                return Err(UsageError(format!("--torque: {v} N m is not finite")).into());
            }
            Some(t.as_slice())
        }
        None => None,
    };
    let noise = common::positive(
        a.expected_noise.unwrap_or(DEFAULT_NOISE),
        "--expected-noise",
        "m",
    )?;
    let max_iterations = a
        .max_iterations
        .unwrap_or(FitSpec::default().max_iterations);
    if max_iterations == 0 {
        return Err(UsageError("--max-iterations 0: must be at least 1".into()).into());
    }
    let fixed = match &a.fix_frame {
        Some(List(v)) => {
            let &[d, ox, oy] = v.as_slice() else {
                return Err(UsageError(format!(
                    "--fix-frame needs three values PSI_DEG,OX,OY, got {} ({})",
                    v.len(),
                    list(v)
                ))
                .into());
            };
            if let Some(x) = v.iter().find(|x| !x.is_finite()) {
                return Err(UsageError(format!("--fix-frame: {x} is not finite")).into());
            }
            Some((d.to_radians(), ox, oy))
        }
        None => None,
    };
    if let Some(b) = &a.base_markers {
        if b.is_empty() || b.iter().any(|l| l.trim().is_empty()) {
            return Err(UsageError(format!(
                "--base-markers '{}': give one or more labels",
                b.join(",")
            ))
            .into());
        }
    }
    common::check_outputs(
        a.json,
        &[
            ("--scenario-out", a.scenario_out.as_ref()),
            ("--overlay", a.overlay.as_ref()),
        ],
    )?;

    let loaded: Vec<Loaded> = a
        .recordings
        .iter()
        .enumerate()
        .map(|(i, p)| load(a, p, i, torques))
        .collect::<Result<_>>()?;
    let marker = a.marker.as_deref().unwrap_or(DEFAULT_MARKER);
    let rest_model = tcp(&setup.chain, &setup.start.theta);
    let (guess, frame_guess) = match (&fixed, &a.base_markers) {
        (Some(f), _) => (
            Some(*f),
            FrameGuessJson {
                source: "fixed",
                rotation_deg: Some(f.0.to_degrees()),
                x: Some(f.1),
                y: Some(f.2),
                base_markers: None,
            },
        ),
        (None, Some(b)) => {
            let f = frame_from_base(&loaded[0], b, rest_model, marker)?;
            (
                Some(f),
                FrameGuessJson {
                    source: "base-markers",
                    rotation_deg: Some(f.0.to_degrees()),
                    x: Some(f.1),
                    y: Some(f.2),
                    base_markers: Some(b.clone()),
                },
            )
        }
        (None, None) => (
            None,
            FrameGuessJson {
                source: "grid",
                rotation_deg: None,
                x: None,
                y: None,
                base_markers: None,
            },
        ),
    };
    let fit_arg = a.fit.unwrap_or(FitArg::Damping);
    let spec = FitSpec {
        damping: match fit_arg {
            FitArg::Damping => DampingFit::Common,
            FitArg::DampingPerJoint => DampingFit::PerJoint,
        },
        damping_rate: a.fit_damping_rate,
        mass_scale: a.fit_mass_scale,
        fit_frame: fixed.is_none(),
        frame: guess,
        fit_onset: !a.fix_onset && a.torque_column.is_none(),
        expected_noise: noise,
        max_iterations,
        solver: setup.scenario.solver,
    };
    let scenario_out = common::open(a.scenario_out.as_ref())?;
    let overlay = common::open(a.overlay.as_ref())?;

    let clock = Instant::now();
    let obs: Vec<Observation> = loaded.iter().map(|l| l.obs.clone()).collect();
    let pb = common::spinner(&format!("fitting {n_rec} recording(s)"));
    let fit = identify(&setup.chain, &setup.start, &obs, &spec);
    pb.finish_and_clear();
    let fit = fit.context("the fit failed")?;
    let wall = clock.elapsed().as_secs_f64();

    let mut warnings = fit.warnings.clone();
    let reach = setup.chain.reach();
    for (i, l) in loaded.iter().enumerate() {
        if l.json.z_span > Z_SPAN_WARN * reach {
            warnings.push(format!(
                "recording {i} ({}): the marker's z spans {:.1} mm, over {} % of the reach: z \
                 is ignored, so the rig's plane must be the mocap x-y plane",
                l.json.file,
                1e3 * l.json.z_span,
                num(100.0 * Z_SPAN_WARN)
            ));
        }
    }
    warnings.extend(report::estimate_warnings(&fit));
    let failed = !fit.converged && fit.rms > FAIL_RATIO * noise;

    let recordings: Vec<RecordingJson> = loaded.iter().map(|l| l.json.clone()).collect();
    let estimates = report::estimates(&fit);
    let p = estimates.len();
    let correlation = CorrelationJson {
        names: estimates.iter().map(|e| e.name.clone()).collect(),
        matrix: (0..p)
            .map(|u| fit.correlation[u * p..(u + 1) * p].to_vec())
            .collect(),
    };
    let mut written = (None, None);
    if !failed {
        let text = fitted_scenario(a, &setup, &fit, &loaded, &estimates);
        common::commit(scenario_out, |w| w.write_all(text.as_bytes()))?;
        common::commit(overlay, |w| {
            hfm_io::tables::overlay::write_overlay(w, &obs, &fit)
        })?;
        written = (
            a.scenario_out.as_ref().map(ToString::to_string),
            a.overlay.as_ref().map(ToString::to_string),
        );
    }
    let report = Report {
        version: common::VERSION,
        command: "identify",
        recordings,
        parameters: Parameters {
            model: ModelJson::of(&setup.scenario),
            start: StartJson {
                theta0: setup.start.theta.clone(),
                omega0: setup.start.omega.clone(),
            },
            fit: FitParams {
                damping: match fit_arg {
                    FitArg::Damping => "common",
                    FitArg::DampingPerJoint => "per-joint",
                },
                damping_rate: a.fit_damping_rate,
                mass_scale: a.fit_mass_scale,
                frame: if fixed.is_some() { "fixed" } else { "fitted" },
                frame_guess,
                onsets: if a.fix_onset {
                    "fixed"
                } else if a.torque_column.is_some() {
                    "torque-column"
                } else {
                    "fitted"
                },
                expected_noise: noise,
                max_iterations,
                fail_ratio: FAIL_RATIO,
            },
        },
        estimates,
        correlation,
        fitted: FittedJson {
            damping: fit.chain.damping().to_vec(),
            damping_rate: fit.chain.damping_rate().to_vec(),
            masses: fit.chain.masses().to_vec(),
            frame: FrameJson {
                rotation_deg: fit.frame.0.to_degrees(),
                x: fit.frame.1,
                y: fit.frame.2,
            },
            onsets: fit.onsets.clone(),
        },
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
        wall_time: wall,
    };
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
        common::eprint(&human(&report));
    }
    for w in &report.warnings {
        common::eprint(&format!("warning: {w}\n"));
    }
    Ok(())
}

/// Equal values as one, else the list.
fn compact(v: &[f64]) -> Vec<f64> {
    if v.iter().all(|x| *x == v[0]) {
        vec![v[0]]
    } else {
        v.to_vec()
    }
}

/// The fitted chain as a scenario file, with what a scenario cannot hold in
/// comments.
fn fitted_scenario(
    a: &IdentifyArgs,
    setup: &common::Setup,
    fit: &Fit,
    loaded: &[Loaded],
    estimates: &[EstimateReport],
) -> String {
    let mut s = setup.scenario.clone();
    s.chain.links = fit.chain.links();
    s.chain.damping = compact(fit.chain.damping());
    s.chain.mass = compact(fit.chain.masses());
    let first = &loaded[0];
    s.torque = match &first.obs.torque {
        TorqueInput::Constant(t) => *t,
        TorqueInput::Samples(v) => v.last().copied().unwrap_or(0.0),
    };
    let end = first.obs.t.last().copied().unwrap_or(0.0);
    let duration = end - fit.onsets[0];
    if duration > 0.0 {
        s.stop = hfm_core::Stop::Duration { duration };
    }
    s.sample_interval = 1.0 / first.json.rate;
    let files: Vec<&str> = a
        .recordings
        .iter()
        .map(|p| p.to_str().unwrap_or("?"))
        .collect();
    let mut out = format!(
        "# Fitted by `hfm identify` (hfm {}) to {}.\n",
        common::VERSION,
        files.join(", ")
    );
    for e in estimates {
        out.push_str(&format!(
            "#   {} = {} +- {} {}\n",
            e.name,
            common::short(e.value),
            common::short(e.std_error),
            e.unit
        ));
    }
    out.push_str(&format!(
        "# Residual RMS {:.4} mm per axis; converged: {}.\n\
         # Not part of a scenario: the mocap frame (rotation {} deg, origin {}, {} m), the \
         onsets ({} s)",
        1e3 * fit.rms,
        fit.converged,
        common::short(fit.frame.0.to_degrees()),
        common::short(fit.frame.1),
        common::short(fit.frame.2),
        fit.onsets
            .iter()
            .map(|&o| common::short(o))
            .collect::<Vec<_>>()
            .join(", ")
    ));
    if a.fit_damping_rate {
        out.push_str(&format!(
            ",\n# and the fitted damping rate b1 = [{}] N m s^2/rad^2 (a scenario has no damping \
             rate: a simulation of this file leaves it out).\n",
            fit.chain
                .damping_rate()
                .iter()
                .map(|&v| common::short(v))
                .collect::<Vec<_>>()
                .join(", ")
        ));
    } else {
        out.push_str("; a fitted damping rate (--fit-damping-rate) could not be written either.\n");
    }
    out.push_str(
        "# [input] torque and [run] duration: the first recording's torque and its time from the \
         onset to its end.\n",
    );
    out.push_str(&hfm_io::scenario_to_toml(&s));
    out
}

fn human(r: &Report) -> String {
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
            TorqueJson::Constant { value } => format!("{} N m", common::short(*value)),
            TorqueJson::Column { column, min, max } => format!(
                "column {column} ({}..{} N m)",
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
        "  {:<width$} {:>14} {:>12} {:>9}  unit\n",
        "parameter", "value", "std error", "rel"
    ));
    for e in &r.estimates {
        let rel = if e.value != 0.0 && e.unit != "deg" && e.unit != "s" && e.unit != "m" {
            format!("{:.3} %", 100.0 * e.std_error / e.value.abs())
        } else {
            String::new()
        };
        out.push_str(&format!(
            "  {:<width$} {:>14} {:>12} {:>9}  {}\n",
            e.name,
            common::short(e.value),
            format!("{:.2e}", e.std_error),
            rel,
            e.unit
        ));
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
    for (what, o) in [("scenario", &r.scenario_out), ("overlay", &r.overlay)] {
        if let Some(o) = o {
            out.push_str(&format!("{what} written to {o}\n"));
        }
    }
    out
}

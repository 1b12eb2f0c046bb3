//! What a fit reports, the same for every front-end: the estimates with
//! their units (the frame rotation in degrees), and the warnings a user
//! needs beyond the fit's own (a clamped damping rate, undefined standard
//! errors).

use super::Fit;
use crate::text::short;

/// One estimate as reported.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct EstimateReport {
    /// Name (`frame_rotation_deg` for the rotation).
    pub name: String,
    /// Value, in `unit`.
    pub value: f64,
    /// Standard error, in `unit` (infinite, `null` in JSON, if not
    /// identified).
    pub std_error: f64,
    /// The confidence interval, in `unit` (`None`: not identified).
    pub interval: Option<[f64; 2]>,
    /// Whether the recordings identify it ([`super::intervals`]).
    pub identified: bool,
    /// Whether it ended on a bound.
    pub at_bound: bool,
    /// The profile-likelihood interval, in `unit` (on request; an open
    /// side is `null` in JSON).
    pub profile: Option<[f64; 2]>,
    /// Unit.
    pub unit: String,
}

/// The unit of an estimate of the fit (the rotation is reported in deg).
pub fn unit_of(name: &str) -> &'static str {
    match name {
        "damping_rate" => "N m s^2/rad^2",
        "damping_scale" | "mass_scale" | "stiffness_scale" => "1",
        "stiffness" => "N m/rad",
        "frame_rotation" => "deg",
        "frame_x" | "frame_y" => "m",
        "delay" => "s",
        n if n.starts_with("onset_") => "s",
        n if n.starts_with("damping") => "N m s/rad",
        _ => "",
    }
}

/// The fit's estimates with their units, the rotation in degrees (and named so).
pub fn estimates(fit: &Fit) -> Vec<EstimateReport> {
    fit.estimates
        .iter()
        .map(|e| {
            if e.name == "frame_rotation" {
                EstimateReport {
                    name: "frame_rotation_deg".into(),
                    value: e.value.to_degrees(),
                    std_error: e.std_error.to_degrees(),
                    interval: e.interval.map(|i| i.map(f64::to_degrees)),
                    identified: e.identified,
                    at_bound: e.at_bound,
                    profile: e.profile.map(|i| i.map(f64::to_degrees)),
                    unit: "deg".into(),
                }
            } else {
                EstimateReport {
                    name: e.name.clone(),
                    value: e.value,
                    std_error: e.std_error,
                    interval: e.interval,
                    identified: e.identified,
                    at_bound: e.at_bound,
                    profile: e.profile,
                    unit: unit_of(&e.name).into(),
                }
            }
        })
        .collect()
}

/// What the fit itself does not warn about: a negative damping rate (the
/// model clamps it at 0) and undefined standard errors (a singular normal
/// matrix: parameters the recordings cannot tell apart).
pub fn estimate_warnings(fit: &Fit) -> Vec<String> {
    let mut w = Vec::new();
    if let Some(e) = fit.estimates.iter().find(|e| e.name == "damping_rate") {
        if e.value < 0.0 {
            w.push(format!(
                "the fitted damping rate is negative ({} N m s^2/rad^2) and the model clamps it \
                 at 0: the recordings show no velocity-dependent damping (leave out \
                 --fit-damping-rate)",
                short(e.value)
            ));
        }
    }
    let undefined: Vec<&str> = fit
        .estimates
        .iter()
        .filter(|e| e.identified && !e.std_error.is_finite())
        .map(|e| e.name.as_str())
        .collect();
    if !undefined.is_empty() {
        w.push(format!(
            "the standard errors of {} are undefined: the fitted parameters cannot be told apart \
             from these recordings (singular normal matrix); fit fewer parameters",
            undefined.join(", ")
        ));
    }
    w
}

/// A fit's figures for a report.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct FitReport {
    /// The estimates.
    pub estimates: Vec<EstimateReport>,
    /// Fitted damping per joint, N m s/rad.
    pub damping: Vec<f64>,
    /// Residual RMS, m.
    pub rms: f64,
    /// The RMS over the expected marker noise.
    pub rms_over_noise: f64,
    /// Lag-one autocorrelation of the residuals (of the first recording).
    pub autocorrelation: f64,
    /// Gauss-Newton iterations.
    pub iterations: usize,
    /// Whether the fit converged.
    pub converged: bool,
    /// The fit's warnings and [`estimate_warnings`].
    pub warnings: Vec<String>,
}

impl FitReport {
    /// Of a fit whose expected marker noise is `noise` (m).
    pub fn of(f: &Fit, noise: f64) -> Self {
        Self {
            estimates: estimates(f),
            damping: f.chain.damping().to_vec(),
            rms: f.rms,
            rms_over_noise: f.rms / noise,
            autocorrelation: f.autocorrelation.first().copied().unwrap_or(f64::NAN),
            iterations: f.iterations,
            converged: f.converged,
            warnings: warnings(f, [], 0.0),
        }
    }
}

/// A marker whose z spans more than this fraction of the chain's reach gets
/// a warning: z is ignored, so the rig's plane must be the mocap x-y plane.
pub const Z_SPAN_WARN: f64 = 0.1;

/// Every warning of a fit, in the order reported: the fit's own, a tilted
/// plane per recording (its file and marker z span, m, on a chain of reach
/// `reach`, m: [`plane_warning`]), then [`estimate_warnings`].
pub fn warnings<'a>(
    fit: &Fit,
    z_spans: impl IntoIterator<Item = (&'a str, f64)>,
    reach: f64,
) -> Vec<String> {
    let planes = z_spans
        .into_iter()
        .enumerate()
        .filter_map(|(i, (file, z))| plane_warning(i, file, z, reach));
    fit.warnings
        .iter()
        .cloned()
        .chain(planes)
        .chain(estimate_warnings(fit))
        .collect()
}

/// The warning for recording `index` (`file`) whose marker's z spans
/// `z_span` (m) on a chain of reach `reach` (m), if it spans too much.
pub fn plane_warning(index: usize, file: &str, z_span: f64, reach: f64) -> Option<String> {
    (z_span > Z_SPAN_WARN * reach).then(|| {
        format!(
            "recording {index} ({file}): the marker's z spans {:.1} mm, over {} % of the reach: z \
             is ignored, so the rig's plane must be the mocap x-y plane",
            1e3 * z_span,
            short(100.0 * Z_SPAN_WARN)
        )
    })
}

/// The fitted mocap frame as reported (rotation in deg).
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct FrameReport {
    /// Rotation of the model axes in the mocap plane, deg (counter-clockwise).
    pub rotation_deg: f64,
    /// The motor axis in the mocap frame, m.
    pub x: f64,
    /// The motor axis in the mocap frame, m.
    pub y: f64,
}

/// The fitted model as reported (`hfm identify --json`'s `fitted`).
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Fitted {
    /// N m s/rad per joint.
    pub damping: Vec<f64>,
    /// N m s^2/rad^2 per joint.
    pub damping_rate: Vec<f64>,
    /// kg per link.
    pub masses: Vec<f64>,
    /// The mocap frame.
    pub frame: FrameReport,
    /// s per recording: when the motor acts.
    pub onsets: Vec<f64>,
    /// The delay from the torque's clock to the recordings', s.
    pub delay: f64,
}

impl Fitted {
    /// Of a fit.
    pub fn of(fit: &Fit) -> Self {
        Self {
            damping: fit.chain.damping().to_vec(),
            damping_rate: fit.chain.damping_rate().to_vec(),
            masses: fit.chain.masses().to_vec(),
            frame: FrameReport {
                rotation_deg: fit.frame.rotation.to_degrees(),
                x: fit.frame.offset[0],
                y: fit.frame.offset[1],
            },
            onsets: fit.onsets.clone(),
            delay: fit.delay,
        }
    }
}

/// The correlation matrix of the estimates, by name.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Correlation {
    /// The estimates' names, the rows' and columns' order.
    pub names: Vec<String>,
    /// Rows.
    pub matrix: Vec<Vec<f64>>,
}

impl Correlation {
    /// Of a fit.
    pub fn of(fit: &Fit) -> Self {
        let p = fit.estimates.len();
        Self {
            names: estimates(fit).into_iter().map(|e| e.name).collect(),
            matrix: (0..p)
                .map(|u| fit.correlation[u * p..(u + 1) * p].to_vec())
                .collect(),
        }
    }
}

/// The optimisation trace as reported: the estimates' names and units
/// ([`estimates`]: the rotation in deg) and one row per iteration.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct TraceReport {
    /// The estimates' names, the order of each row's values.
    pub names: Vec<String>,
    /// The iterations.
    pub steps: Vec<super::TraceStep>,
}

impl TraceReport {
    /// Of a fit.
    pub fn of(fit: &Fit) -> Self {
        let rotation = fit
            .estimates
            .iter()
            .position(|e| e.name == "frame_rotation");
        Self {
            names: estimates(fit).into_iter().map(|e| e.name).collect(),
            steps: (fit.trace.iter())
                .map(|s| {
                    let mut s = s.clone();
                    if let Some(k) = rotation {
                        s.values[k] = s.values[k].to_degrees();
                    }
                    s
                })
                .collect(),
        }
    }
}

//! Recordings -> observations: what [`hfm_core::identify`] fits, read from a
//! recording file as `hfm identify` and the Python bindings read it, with a
//! summary of each recording for the reports, and the mocap frame from the
//! base-plate markers ([`hfm_core::frame`]: BASE1 on the motor axis, +x
//! towards BASE2, BASE3 on the +y side).

use super::{read_recording, CsvOptions, Marker, Recording};
use crate::error::{Error, Result};
use hfm_core::frame::{FrameError, FrameTransform};
use hfm_core::identify::{Observation, TorqueInput};
use serde::Serialize;
use std::path::Path;

/// The tip marker's default label (`hfm identify --marker`; the label of a
/// CSV file's x, y columns).
pub const DEFAULT_MARKER: &str = "TCP";

/// A marker needs at least this many valid frames to be fitted.
pub const MIN_VALID_FRAMES: usize = 3;

/// Where a recording's torque comes from.
#[derive(Debug, Clone, PartialEq)]
pub enum TorqueSource {
    /// A known constant torque from the onset on, N m.
    Constant(f64),
    /// The torque column of a CSV recording (its name), N m, held from
    /// sample to sample.
    Column(String),
    /// The commands of a rig record ([`super::rig_record`]).
    Recorded,
}

/// The torque of a recording, as reported.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(tag = "kind", rename_all = "lowercase")]
pub enum TorqueSummary {
    /// N m.
    Constant {
        /// N m.
        value: f64,
    },
    /// N m, from a CSV column.
    Column {
        /// Column name.
        column: String,
        /// Smallest value, N m.
        min: f64,
        /// Largest value, N m.
        max: f64,
    },
    /// The commands of a rig record, N m.
    Commands {
        /// Number of commands.
        count: usize,
        /// Smallest, N m.
        min: f64,
        /// Largest, N m.
        max: f64,
        /// The host clock minus the mocap's, estimated, s.
        clock_offset: f64,
    },
}

/// What a recording gives the fit, as reported (`hfm identify --json`'s
/// `recordings`).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RecordingSummary {
    /// The file as given.
    pub file: String,
    /// `c3d`, `csv` or `rig-record`.
    pub format: &'static str,
    /// The marker's label as found in the file.
    pub marker: String,
    /// Number of frames.
    pub frames: usize,
    /// Frames where the marker is missing.
    pub missing: usize,
    /// Frame rate, Hz.
    pub rate: f64,
    /// Time of the first frame, s.
    pub t_first: f64,
    /// Time from the first to the last frame, s.
    pub duration: f64,
    /// The torque.
    pub torque: TorqueSummary,
    /// z span of the marker's valid frames, m (the fit ignores z).
    pub z_span: f64,
}

/// One recording read for the fit.
#[derive(Debug, Clone)]
pub struct Observed {
    /// The summary for the reports.
    pub summary: RecordingSummary,
    /// What the fit takes.
    pub observation: Observation,
    /// The whole recording (other markers, e.g. the base plate's).
    pub recording: Recording,
}

/// Why a recording cannot be observed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ObserveProblem {
    /// The marker is not in the file.
    #[error("no marker `{label}` (markers: {markers})")]
    NoMarker {
        /// The label asked for.
        label: String,
        /// The file's labels, comma-separated.
        markers: String,
    },
    /// The marker is seen in too few frames.
    #[error("marker `{label}` is present in {valid} of {frames} frames: at least 3 are needed")]
    TooFewFrames {
        /// The marker.
        label: String,
        /// Frames where it is seen.
        valid: usize,
        /// All frames.
        frames: usize,
    },
    /// A torque column was asked of a C3D file.
    #[error("a C3D file has no torque column")]
    NoTorqueInC3d,
    /// The CSV file has no such torque column.
    #[error("no torque column `{0}`")]
    NoTorqueColumn(String),
    /// A torque cell is empty.
    #[error("torque column `{column}` is empty at t = {t} s (frame {frame})")]
    EmptyTorque {
        /// Column name.
        column: String,
        /// Time of the frame, s.
        t: f64,
        /// Frame index.
        frame: usize,
    },
    /// A rig record was given a torque, or a recording needs one.
    #[error("{0}")]
    TorqueOfRecord(&'static str),
    /// A constant torque is not finite.
    #[error("torque {0} N m is not finite")]
    Torque(f64),
    /// A base-plate marker is missing from the file or from every frame.
    #[error("base marker `{label}`: {why}")]
    BaseMarker {
        /// Its label.
        label: String,
        /// `not in the file (markers: ..)` or `missing in every frame`.
        why: String,
    },
    /// The base markers do not make a frame.
    #[error("base markers {labels}: {source}")]
    BaseFrame {
        /// The labels given, in the order BASE1, BASE2, BASE3.
        labels: String,
        /// Why (in terms of BASE1..BASE3, the order given).
        source: FrameError,
    },
}

fn problem(path: &Path, problem: ObserveProblem) -> Error {
    Error::Observe {
        path: path.to_path_buf(),
        problem,
    }
}

fn labels(rec: &Recording) -> String {
    rec.labels().collect::<Vec<_>>().join(", ")
}

/// Read the recording at `path` (C3D if the extension is `.c3d`, else CSV
/// read with `csv`) and take the marker `marker` and the torque from it.
pub fn observe(
    path: &Path,
    csv: &CsvOptions,
    marker: &str,
    torque: &TorqueSource,
) -> Result<Observed> {
    let c3d = path
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("c3d"));
    if c3d && matches!(torque, TorqueSource::Column(_)) {
        return Err(problem(path, ObserveProblem::NoTorqueInC3d));
    }
    let read_error = |source| Error::ReadRecording {
        path: path.to_path_buf(),
        source,
    };
    if !c3d && super::rig_record::sniff(path).map_err(read_error)? {
        let text = std::fs::read_to_string(path).map_err(read_error)?;
        {
            if *torque != TorqueSource::Recorded {
                return Err(problem(
                    path,
                    ObserveProblem::TorqueOfRecord(
                        "a rig record carries its own torque commands: give no torque for it",
                    ),
                ));
            }
            return super::rig_record::observe_rig_record(&text, path);
        }
    }
    if *torque == TorqueSource::Recorded {
        return Err(problem(
            path,
            ObserveProblem::TorqueOfRecord(
                "not a rig record (`hfm rig run --record`): give its torque",
            ),
        ));
    }
    let rec = read_recording(path, csv)?;
    let m = rec.marker(marker).ok_or_else(|| {
        problem(
            path,
            ObserveProblem::NoMarker {
                label: marker.into(),
                markers: labels(&rec),
            },
        )
    })?;
    let valid = (0..m.len()).filter(|&i| m.is_present(i)).count();
    if valid < MIN_VALID_FRAMES {
        return Err(problem(
            path,
            ObserveProblem::TooFewFrames {
                label: m.label.clone(),
                valid,
                frames: m.len(),
            },
        ));
    }
    let (input, summary) = match torque {
        TorqueSource::Constant(v) if !v.is_finite() => {
            return Err(problem(path, ObserveProblem::Torque(*v)))
        }
        TorqueSource::Constant(v) => (
            TorqueInput::Constant(*v),
            TorqueSummary::Constant { value: *v },
        ),
        TorqueSource::Recorded => unreachable!("a rig record returned above"),
        TorqueSource::Column(col) => {
            let tau = rec
                .torque
                .as_ref()
                .ok_or_else(|| problem(path, ObserveProblem::NoTorqueColumn(col.clone())))?;
            if let Some(i) = tau.iter().position(|v| v.is_nan()) {
                return Err(problem(
                    path,
                    ObserveProblem::EmptyTorque {
                        column: col.clone(),
                        t: rec.t[i],
                        frame: i,
                    },
                ));
            }
            let min = tau.iter().copied().fold(f64::INFINITY, f64::min);
            let max = tau.iter().copied().fold(f64::NEG_INFINITY, f64::max);
            (
                TorqueInput::Samples(tau.clone()),
                TorqueSummary::Column {
                    column: col.clone(),
                    min,
                    max,
                },
            )
        }
    };
    let (zlo, zhi) = (0..m.len())
        .filter_map(|i| m.position(i))
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), p| {
            (lo.min(p[2]), hi.max(p[2]))
        });
    let summary = RecordingSummary {
        file: path.display().to_string(),
        format: if c3d { "c3d" } else { "csv" },
        marker: m.label.clone(),
        frames: rec.len(),
        missing: m.missing(),
        rate: rec.rate,
        t_first: rec.t[0],
        duration: rec.duration(),
        torque: summary,
        z_span: zhi - zlo,
    };
    let observation = Observation {
        t: rec.t.clone(),
        xy: m.x.iter().zip(&m.y).map(|(&x, &y)| [x, y]).collect(),
        torque: input,
    };
    Ok(Observed {
        summary,
        observation,
        recording: rec,
    })
}

/// Mean position of a marker's valid frames (m), `None` if it is never seen.
pub fn mean_position(m: &Marker) -> Option<[f64; 3]> {
    let (mut sum, mut n) = ([0.0; 3], 0usize);
    for p in (0..m.len()).filter_map(|i| m.position(i)) {
        for (s, v) in sum.iter_mut().zip(p) {
            *s += v;
        }
        n += 1;
    }
    (n > 0).then(|| sum.map(|s| s / n as f64))
}

/// The mocap frame from the base-plate markers of `observed`'s recording,
/// labelled `labels` in the order BASE1 (on the motor axis), BASE2 (on the
/// model's +x axis), BASE3 (off that line, on its +y side): each marker's
/// mean position over its valid frames, then
/// [`FrameTransform::from_base_markers`] (the rig's convention).
pub fn base_frame(
    observed: &Observed,
    path: &Path,
    labels_: &[String; 3],
) -> Result<FrameTransform> {
    let rec = &observed.recording;
    let mut means = [[0.0; 3]; 3];
    for (mean, label) in means.iter_mut().zip(labels_) {
        let why = match rec.marker(label) {
            None => format!("not in the file (markers: {})", labels(rec)),
            Some(m) => match mean_position(m) {
                Some(p) => {
                    *mean = p;
                    continue;
                }
                None => "missing in every frame".into(),
            },
        };
        return Err(problem(
            path,
            ObserveProblem::BaseMarker {
                label: label.clone(),
                why,
            },
        ));
    }
    FrameTransform::from_base_markers(means[0], means[1], means[2]).map_err(|source| {
        problem(
            path,
            ObserveProblem::BaseFrame {
                labels: labels_.join(","),
                source,
            },
        )
    })
}

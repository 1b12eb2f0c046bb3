//! Motion-capture recordings of the chain's tip (and any other markers),
//! read from CSV files or C3D files (the binary format Vicon and most
//! motion-capture systems export) into one type, [`Recording`].
//!
//! Positions are in metres, time in seconds, torque in N m. A sample where a
//! marker was not seen (occluded, an empty or `NaN` CSV cell, a C3D point
//! with a negative residual) is `NaN` in all three coordinates.
//!
//! ```
//! use hfm_io::recording::{parse_csv_recording, CsvOptions, Units};
//! let text = "t,x,y,tau\n0,100,0,0.05\n0.001,,,0.05\n0.002,98,12,0.05\n";
//! let opts = CsvOptions { units: Units::Millimetres, ..CsvOptions::default() };
//! let rec = parse_csv_recording(text, "inline.csv", &opts).unwrap();
//! assert_eq!(rec.rate, 1000.0);
//! let tcp = rec.marker("TCP").unwrap();
//! assert_eq!(tcp.x[0], 0.1);
//! assert!(tcp.x[1].is_nan());
//! assert_eq!(rec.torque.as_deref(), Some(&[0.05, 0.05, 0.05][..]));
//! ```

mod c3d;
mod csv;
pub mod observe;
pub mod rig_record;

pub use self::c3d::{parse_c3d, read_c3d, C3dProblem};
pub use self::csv::{parse_csv_recording, read_csv_recording, CsvOptions, CsvProblem};
pub use self::observe::{
    base_frame, observe, ObserveProblem, Observed, RecordingSummary, TorqueSource, TorqueSummary,
};

use crate::error::Result;
use std::path::Path;

/// Length unit of the positions in a CSV recording.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Units {
    /// Metres (the default).
    #[default]
    Metres,
    /// Millimetres (what most motion-capture software exports).
    Millimetres,
}

impl Units {
    /// Metres per unit.
    pub fn to_metres(self) -> f64 {
        match self {
            Units::Metres => 1.0,
            Units::Millimetres => 1e-3,
        }
    }
}

/// One marker's trajectory: positions in metres, one per frame of the
/// recording, `NaN` in all three coordinates where the marker is missing.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Marker {
    /// The label (trimmed), e.g. `TCP`.
    pub label: String,
    /// x (m).
    pub x: Vec<f64>,
    /// y (m).
    pub y: Vec<f64>,
    /// z (m); `0` for a planar CSV recording without a z column.
    pub z: Vec<f64>,
}

impl Marker {
    /// Number of frames.
    pub fn len(&self) -> usize {
        self.x.len()
    }

    /// Whether the marker has no frames.
    pub fn is_empty(&self) -> bool {
        self.x.is_empty()
    }

    /// Whether the marker was seen in `frame` (false past the end).
    pub fn is_present(&self, frame: usize) -> bool {
        self.position(frame).is_some()
    }

    /// The position `[x, y, z]` (m) in `frame`, `None` where the marker is
    /// missing or past the end.
    pub fn position(&self, frame: usize) -> Option<[f64; 3]> {
        let p = [
            *self.x.get(frame)?,
            *self.y.get(frame)?,
            *self.z.get(frame)?,
        ];
        p.iter().all(|v| !v.is_nan()).then_some(p)
    }

    /// Number of frames where the marker is missing.
    pub fn missing(&self) -> usize {
        (0..self.len()).filter(|&i| !self.is_present(i)).count()
    }
}

/// A motion-capture recording: uniformly sampled frames of marker positions
/// and, from a CSV file with a torque column, the motor torque.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Recording {
    /// Frame rate (Hz).
    pub rate: f64,
    /// Time of each frame (s): the file's time column, or `i / rate` from 0.
    pub t: Vec<f64>,
    /// The markers, in file order; each has `t.len()` frames.
    pub markers: Vec<Marker>,
    /// Motor torque (N m) per frame, if the file has a torque column
    /// (`NaN` where a cell is empty).
    pub torque: Option<Vec<f64>>,
}

impl Recording {
    /// The marker labelled `label`: an exact match, else the only one that
    /// matches ignoring ASCII case, else the only one whose label ends in
    /// `:label` (Vicon's `Subject:Marker`), ignoring case.
    pub fn marker(&self, label: &str) -> Option<&Marker> {
        if let Some(m) = self.markers.iter().find(|m| m.label == label) {
            return Some(m);
        }
        let unique = |pred: &dyn Fn(&Marker) -> bool| {
            let mut it = self.markers.iter().filter(|m| pred(m));
            match (it.next(), it.next()) {
                (Some(m), None) => Some(m),
                _ => None,
            }
        };
        unique(&|m| m.label.eq_ignore_ascii_case(label)).or_else(|| {
            unique(&|m| {
                m.label
                    .rsplit_once(':')
                    .is_some_and(|(_, tail)| tail.trim().eq_ignore_ascii_case(label))
            })
        })
    }

    /// The labels of the markers, in file order.
    pub fn labels(&self) -> impl Iterator<Item = &str> {
        self.markers.iter().map(|m| m.label.as_str())
    }

    /// Number of frames.
    pub fn len(&self) -> usize {
        self.t.len()
    }

    /// Whether the recording has no frames.
    pub fn is_empty(&self) -> bool {
        self.t.is_empty()
    }

    /// Time from the first to the last frame (s); 0 for fewer than two.
    pub fn duration(&self) -> f64 {
        match (self.t.first(), self.t.last()) {
            (Some(a), Some(b)) => b - a,
            _ => 0.0,
        }
    }
}

/// Read a recording: a C3D file if the extension is `.c3d` (any case),
/// otherwise a CSV file read with `csv`.
pub fn read_recording(path: impl AsRef<Path>, csv: &CsvOptions) -> Result<Recording> {
    let path = path.as_ref();
    let is_c3d = path
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("c3d"));
    if is_c3d {
        read_c3d(path)
    } else {
        read_csv_recording(path, csv)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn marker(label: &str) -> Marker {
        Marker {
            label: label.into(),
            x: vec![1.0, f64::NAN],
            y: vec![2.0, 0.0],
            z: vec![3.0, 0.0],
        }
    }

    #[test]
    fn marker_lookup_exact_case_and_subject_prefix() {
        let rec = Recording {
            rate: 1.0,
            t: vec![0.0, 1.0],
            markers: vec![marker("Rig:TCP"), marker("base1"), marker("Base1x")],
            torque: None,
        };
        assert_eq!(rec.marker("base1").unwrap().label, "base1");
        assert_eq!(rec.marker("BASE1").unwrap().label, "base1");
        assert_eq!(rec.marker("tcp").unwrap().label, "Rig:TCP");
        assert!(rec.marker("nope").is_none());
        let m = rec.marker("Rig:TCP").unwrap();
        assert_eq!(m.position(0), Some([1.0, 2.0, 3.0]));
        assert_eq!(m.position(1), None);
        assert_eq!(m.position(2), None);
        assert_eq!(m.missing(), 1);
        assert_eq!(rec.duration(), 1.0);
        assert_eq!(rec.labels().collect::<Vec<_>>().len(), 3);
    }
}

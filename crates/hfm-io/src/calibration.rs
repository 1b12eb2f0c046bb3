//! The rig's calibration file (TOML): the mocap frame of
//! [`hfm_core::frame::FrameTransform`] as `rotation_deg` (deg,
//! counter-clockwise, model axes in the mocap plane) and `offset` (m, the
//! motor axis in mocap x-y). `hfm identify --calibration-out` writes the
//! fitted frame in it; `hfm rig run --calibration` reads it.
//!
//! ```
//! use hfm_core::frame::FrameTransform;
//! let f = FrameTransform::new(0.35, [0.31, -0.12]);
//! let text = hfm_io::calibration::calibration_toml(&f, "from a test");
//! let back = hfm_io::calibration::parse_calibration(&text, "inline").unwrap();
//! assert!((back.rotation - 0.35).abs() < 1e-15 && back.offset == [0.31, -0.12]);
//! ```

use crate::error::{Error, Result};
use crate::scenario::toml_float;
use hfm_core::frame::FrameTransform;
use serde::Deserialize;
use std::path::Path;

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct Calibration {
    rotation_deg: f64,
    offset: [f64; 2],
}

fn problem(path: &Path, problem: String) -> Error {
    Error::Calibration {
        path: path.to_path_buf(),
        problem,
    }
}

/// Parse a calibration file's text; `origin` names it in errors.
pub fn parse_calibration(text: &str, origin: impl AsRef<Path>) -> Result<FrameTransform> {
    let path = origin.as_ref();
    let c: Calibration = toml::from_str(text).map_err(|e| {
        problem(
            path,
            e.message().split_whitespace().collect::<Vec<_>>().join(" "),
        )
    })?;
    if !(c.rotation_deg.is_finite() && c.offset.iter().all(|v| v.is_finite())) {
        return Err(problem(path, "the values must be finite".into()));
    }
    Ok(FrameTransform::new(c.rotation_deg.to_radians(), c.offset))
}

/// Read a calibration file.
pub fn read_calibration(path: impl AsRef<Path>) -> Result<FrameTransform> {
    let path = path.as_ref();
    let text = std::fs::read_to_string(path).map_err(|e| problem(path, e.to_string()))?;
    parse_calibration(&text, path)
}

/// The text of a calibration file for `frame`, with `comment` on top
/// (every number in the shortest text that reads back to the same value).
pub fn calibration_toml(frame: &FrameTransform, comment: &str) -> String {
    let mut out = String::new();
    for line in comment.lines() {
        out.push_str(&format!("# {line}\n"));
    }
    out.push_str(&format!(
        "rotation_deg = {}\noffset = [{}, {}]\n",
        toml_float(frame.rotation.to_degrees()),
        toml_float(frame.offset[0]),
        toml_float(frame.offset[1])
    ));
    out
}

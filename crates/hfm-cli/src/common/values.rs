//! Checked values of flags: pairs, positive numbers, the cap of a first
//! cycle, and output folders.

use super::{Setup, ANALYSIS_MAX_DURATION};
use crate::args::List;
use crate::exit::UsageError;
use anyhow::Result;

/// The folder of `--out`, created if missing, and a staging folder in it
/// whose files are moved into it when complete; an unusable folder is bad
/// input, found before any work.
pub fn out_folder(out: &std::path::Path) -> Result<hfm_io::temporaries::StagingDir> {
    folder("--out", out)
}

/// [`out_folder`] for the folder of flag `flag`.
pub fn folder(flag: &str, out: &std::path::Path) -> Result<hfm_io::temporaries::StagingDir> {
    let unusable = |why: String| UsageError(format!("{flag} {}: {why}", out.display()));
    if out.exists() && !out.is_dir() {
        return Err(unusable("exists and is not a folder".into()).into());
    }
    std::fs::create_dir_all(out)
        .map_err(|e| unusable(format!("cannot create the folder ({e})")))?;
    Ok(hfm_io::temporaries::StagingDir::create(out)
        .map_err(|e| unusable(format!("cannot write in the folder ({e})")))?)
}

/// Exactly two values of a list flag.
pub fn pair(v: &List, flag: &str, names: &str) -> Result<(f64, f64)> {
    match v.0.as_slice() {
        &[a, b] => Ok((a, b)),
        other => Err(UsageError(format!(
            "{flag} needs two values {names}, got {} ({})",
            other.len(),
            crate::args::list(other)
        ))
        .into()),
    }
}

/// A positive, finite number of a flag.
pub fn positive(v: f64, flag: &str, unit: &str) -> Result<f64> {
    if v.is_finite() && v > 0.0 {
        Ok(v)
    } else {
        Err(UsageError(format!("{flag} {v}: must be positive and finite ({unit})")).into())
    }
}

/// The cap of a first cycle: the flag, else the file's `[run] max_duration`,
/// else [`ANALYSIS_MAX_DURATION`].
pub fn max_duration(setup: &Setup, flag: Option<f64>) -> Result<f64> {
    match (flag, setup.file_max_duration) {
        (Some(v), _) => positive(v, "--max-duration", "s"),
        (None, Some(v)) => positive(v, "[run] max_duration of the scenario file", "s"),
        (None, None) => Ok(ANALYSIS_MAX_DURATION),
    }
}

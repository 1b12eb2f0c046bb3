//! Shards and merges in Python: a function called with `shard=(i, n)`
//! returns its part as plain data (the dict of a part file, hfm_io::part),
//! and called with `parts=[...]` merges them into what the whole call
//! returns. Parts travel as JSON-able dicts (to a Dask or Ray worker and
//! back), never as Rust objects; `json` writes and reads every float exactly.

use hfm_core::analysis::Shard;
use hfm_io::part::{check_whole, parse_part, Part};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;

pub use hfm_io::part::fingerprint_of as study_of;

/// What a call with `shard=` and `parts=` asks for.
pub enum Request<'a, 'py> {
    /// Neither: the whole study.
    Whole,
    /// `shard=(i, n)`: that part, returned as plain data.
    Shard(Shard),
    /// `parts=[...]`: the parts to merge.
    Parts(&'a Bound<'py, PyAny>),
}

/// The request of `shard=` and `parts=` (one of them at most).
pub fn request<'a, 'py>(
    shard: Option<(usize, usize)>,
    parts: Option<&'a Bound<'py, PyAny>>,
) -> PyResult<Request<'a, 'py>> {
    match (shard, parts) {
        (Some(_), Some(_)) => Err(PyValueError::new_err(
            "shard computes a part, parts merges them: give one, not both",
        )),
        (Some(s), None) => Ok(Request::Shard(shard_of(s)?)),
        (None, Some(p)) => Ok(Request::Parts(p)),
        (None, None) => Ok(Request::Whole),
    }
}

/// `shard=(i, n)` as a checked shard.
pub fn shard_of(shard: (usize, usize)) -> PyResult<Shard> {
    Shard::new(shard.0, shard.1).map_err(|e| PyValueError::new_err(format!("shard: {e}")))
}

/// A shard's part as the dict `json.loads` makes of its part file.
pub fn part_to_py<'py, R: serde::Serialize>(
    py: Python<'py>,
    command: &str,
    study: String,
    shard: Shard,
    items: usize,
    results: R,
) -> PyResult<Bound<'py, PyAny>> {
    super::to_py(
        py,
        &Part::new(command, Vec::new(), study, shard, items, results),
    )
}

/// The items of `parts` (dicts from [`part_to_py`], or part files read with
/// `json.load`), checked to be one whole study of `command` with the
/// fingerprint `study` (the inputs of this call).
pub fn items_of<R: for<'de> serde::Deserialize<'de>>(
    py: Python<'_>,
    parts: &Bound<'_, PyAny>,
    command: &str,
    study: &str,
) -> PyResult<Vec<R>> {
    let dumps = py.import("json")?.getattr("dumps")?;
    let mut read: Vec<(String, Part<Vec<R>>)> = Vec::new();
    for (k, p) in parts.try_iter()?.enumerate() {
        let text: String = dumps.call1((p?,))?.extract()?;
        let name = format!("parts[{k}]");
        let part: Part<Vec<R>> =
            parse_part(&text).map_err(|e| PyValueError::new_err(format!("{name}: {e}")))?;
        if part.command != command {
            return Err(PyValueError::new_err(format!(
                "{name}: a part of {}, not of {command}",
                part.command
            )));
        }
        read.push((name, part));
    }
    let named: Vec<(String, &Part<Vec<R>>)> = read.iter().map(|(n, p)| (n.clone(), p)).collect();
    check_whole(&named).map_err(PyValueError::new_err)?;
    if read[0].1.study != study {
        return Err(PyValueError::new_err(format!(
            "the parts were computed from other inputs ({}) than this call's ({study})",
            read[0].1.study
        )));
    }
    Ok(read.into_iter().flat_map(|(_, p)| p.results).collect())
}

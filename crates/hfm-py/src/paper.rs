//! The paper's reproduction from Python: the study layer's
//! [`hfm_study::paper::reproduce`], the same call as `hfm paper` makes (the
//! CLI then draws the figures; here the numbers come back).

use crate::{is_runtime, solver_options, to_py, Chain};
use hfm_study::paper::{reproduce, PaperSpec};
use hfm_study::Study;
use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyDict;

/// The study's error as a Python exception: a bad size or input is a
/// `ValueError`, a failed computation a `RuntimeError`.
fn study_err(e: hfm_study::Error) -> PyErr {
    let message = e.to_string();
    match e {
        hfm_study::Error::Core { during, source } if is_runtime(&source) => {
            PyRuntimeError::new_err(format!("{during}: {source}"))
        }
        hfm_study::Error::Core { during, source } => {
            PyValueError::new_err(format!("{during}: {source}"))
        }
        hfm_study::Error::InvalidSpec { .. } => PyValueError::new_err(message),
    }
}

/// The reproduction of the paper on `chain` (default: the paper's rig):
/// every claim beside this run's value, the parameters and the key figures,
/// as `hfm paper --json` reports them (the figures themselves are drawn by
/// the CLI). `None` keeps the default of `hfm paper` (50 runs, 20 seeds, a
/// 400-cell grid).
#[pyfunction]
#[pyo3(signature = (chain=None, runs=None, seeds=None, grid=None, rtol=None, atol=None,
                    method="auto"))]
#[allow(clippy::too_many_arguments)]
pub fn paper<'py>(
    py: Python<'py>,
    chain: Option<&Chain>,
    runs: Option<usize>,
    seeds: Option<u64>,
    grid: Option<usize>,
    rtol: Option<f64>,
    atol: Option<f64>,
    method: &str,
) -> PyResult<Bound<'py, PyDict>> {
    let chain = chain.map_or_else(hfm_core::Chain::paper_rig, |c| c.chain.clone());
    let study = Study::new(chain, solver_options(rtol, atol, method)?);
    let d = PaperSpec::default();
    let spec = PaperSpec {
        runs: runs.unwrap_or(d.runs),
        seeds: seeds.unwrap_or(d.seeds),
        grid: grid.unwrap_or(d.grid),
    };
    let run = py
        .detach(|| reproduce(&study, &spec, &mut ()))
        .map_err(study_err)?;
    let out = PyDict::new(py);
    out.set_item("claims", to_py(py, &run.claims)?)?;
    out.set_item("parameters", to_py(py, &run.parameters)?)?;
    out.set_item("warnings", run.warnings.clone())?;
    out.set_item("window_deg", run.fig3.window.to_degrees())?;
    out.set_item("coverage", run.coverage.coverage)?;
    out.set_item("coverage_per_start", run.coverage.per_start.clone())?;
    out.set_item(
        "coverage_two_starts",
        hfm_study::figures::two_start_coverage(&run.coverage),
    )?;
    out.set_item("fitted_damping", run.fit.chain.damping().to_vec())?;
    out.set_item("targets", run.target_lines.clone())?;
    Ok(out)
}

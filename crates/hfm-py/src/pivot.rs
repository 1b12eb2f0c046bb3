//! `hfm.pivot`: the spread about a pivot against the free chain's, as
//! `hfm pivot` computes it (the same core call and defaults).

use crate::{py_err, solver_options, to_py, with_noise, Chain};
use hfm_core::control::pivot::{
    self as core, compare, peg_grid, PivotSpec, DEFAULT_PEG_RADIUS, DEFAULT_SEARCH_STEP,
};
use hfm_core::State;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;

/// Does a pivot reduce the uncertainty? The free chain's earliest torque
/// through `target` against the earliest torque whose path touches one of
/// the chain's pegs first, each in the same open-loop Monte Carlo; or, with
/// `search=(x0, x1, y0, y1)` (m), one peg of `peg_radius` at each position of
/// a grid of `search_step` over that rectangle. Returns `hfm pivot --json`'s
/// `comparison` or `search`.
#[pyfunction]
#[pyo3(signature = (chain, target, runs=None, seed=None, param_error=None, noise=None,
                    torque_range=None, grid=None, rtol=None, atol=None, method="auto",
                    search=None, search_step=None, peg_radius=None))]
#[allow(clippy::too_many_arguments)]
pub fn pivot<'py>(
    py: Python<'py>,
    chain: &Chain,
    target: (f64, f64),
    runs: Option<usize>,
    seed: Option<u64>,
    param_error: Option<f64>,
    noise: Option<f64>,
    torque_range: Option<(f64, f64)>,
    grid: Option<usize>,
    rtol: Option<f64>,
    atol: Option<f64>,
    method: &str,
    search: Option<(f64, f64, f64, f64)>,
    search_step: Option<f64>,
    peg_radius: Option<f64>,
) -> PyResult<Bound<'py, PyAny>> {
    let c = &chain.chain;
    let mut spec = PivotSpec::new([target.0, target.1]);
    spec.runs = runs.unwrap_or(spec.runs);
    spec.seed = seed.unwrap_or(spec.seed);
    spec.uncertainty = with_noise(spec.uncertainty, param_error, noise);
    spec.reach.torque_range = torque_range.unwrap_or(spec.reach.torque_range);
    spec.reach.grid = grid.unwrap_or(spec.reach.grid);
    spec.reach.solver = solver_options(rtol, atol, method)?;
    spec.validate().map_err(py_err)?;
    let start = State::straight(c.links(), 0.0);
    match search {
        None if c.obstacles().is_none() => Err(PyValueError::new_err(
            "obstacles: pivot() needs a chain among pegs, or search=(x0, x1, y0, y1)",
        )),
        None => {
            let r = py.detach(|| compare(c, &start, &spec)).map_err(py_err)?;
            to_py(py, &r)
        }
        Some((x0, x1, y0, y1)) => {
            let step = search_step.unwrap_or(DEFAULT_SEARCH_STEP);
            let radius = peg_radius.unwrap_or(DEFAULT_PEG_RADIUS);
            let pegs = peg_grid(c, spec.target, [x0, x1, y0, y1], step, radius).map_err(py_err)?;
            let contact = c.obstacles().map(|o| o.contact).unwrap_or_default();
            let r = py
                .detach(|| core::search(c, &start, &spec, &pegs, contact, &|_| {}))
                .map_err(py_err)?;
            to_py(py, &r)
        }
    }
}

//! The analyses from Python: `sweep` and `coverage` build the core's
//! [`SweepSpec`] and [`CoverageSpec`] from keyword arguments (`None`: the
//! spec's default, the CLI's) and make the same library call as `hfm sweep`
//! and `hfm workspace` ([`run_sweep`], [`run_coverage`]), so every number the
//! CLI's `--json` reports comes back, with the same keys.

use crate::{arr, py_err, solver_options, to_py, Chain};
use hfm_core::analysis::sweep_spec::{DEFAULT_COUNT, DEFAULT_TORQUE_RANGE};
use hfm_core::analysis::{
    run_coverage, run_sweep, CoverageSpec, Spacing, SweepSpec, TorqueSet, TorqueSpec,
};
use hfm_core::{Method, SolverOptions};
use numpy::{PyArray1, PyArrayMethods};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};

/// The solver of the keyword arguments; `method=None` is the core's default.
fn solver(rtol: Option<f64>, atol: Option<f64>, method: Option<&str>) -> PyResult<SolverOptions> {
    solver_options(rtol, atol, method.unwrap_or(Method::default().name()))
}

/// A serde value as a Python dict.
fn dict_of<'py, T: serde::Serialize>(py: Python<'py>, v: &T) -> PyResult<Bound<'py, PyDict>> {
    Ok(to_py(py, v)?.cast_into::<PyDict>()?)
}

fn spacing_of(name: Option<&str>) -> PyResult<Spacing> {
    match name {
        None => Ok(Spacing::default()),
        Some("lin") => Ok(Spacing::Lin),
        Some("log") => Ok(Spacing::Log),
        Some(other) => Err(PyValueError::new_err(format!(
            "spacing = {other:?}: must be 'lin' or 'log'"
        ))),
    }
}

/// A family of constant-torque first-cycle paths and where adjacent paths
/// cross (paper Fig. 3, 6), as `hfm sweep --json` reports it: `paths` (each
/// with its samples `t`, `x`, `y`, `phi` as arrays), `crossings`,
/// `non_intersecting_window`, `torques`, `starts`, `crossing_noise` and the
/// `spec` that ran. `torques` (a list, N m) or `torque_range` with `count`
/// and `spacing` ('lin' or 'log'); `starts_deg`: all links at each angle, at
/// rest. `None` keeps the CLI's default.
#[pyfunction]
#[pyo3(signature = (chain, torques=None, torque_range=None, count=None, spacing=None,
                    starts_deg=None, duration=None, max_duration=None, max_spacing=None,
                    rtol=None, atol=None, method=None))]
#[allow(clippy::too_many_arguments)]
pub fn sweep<'py>(
    py: Python<'py>,
    chain: &Chain,
    torques: Option<Vec<f64>>,
    torque_range: Option<(f64, f64)>,
    count: Option<usize>,
    spacing: Option<&str>,
    starts_deg: Option<Vec<f64>>,
    duration: Option<f64>,
    max_duration: Option<f64>,
    max_spacing: Option<f64>,
    rtol: Option<f64>,
    atol: Option<f64>,
    method: Option<&str>,
) -> PyResult<Bound<'py, PyDict>> {
    let d = SweepSpec::default();
    let torques = match (torques, torque_range, count, spacing) {
        (Some(v), None, None, None) => TorqueSet::List(v),
        (Some(_), ..) => {
            return Err(PyValueError::new_err(
                "torques: give a list or torque_range (with count, spacing), not both",
            ))
        }
        (None, range, count, spacing) => {
            let (lo, hi) = range.unwrap_or(DEFAULT_TORQUE_RANGE);
            TorqueSet::Range {
                lo,
                hi,
                count: count.unwrap_or(DEFAULT_COUNT),
                spacing: spacing_of(spacing)?,
            }
        }
    };
    let spec = SweepSpec {
        torques,
        starts_deg: starts_deg.unwrap_or(d.starts_deg),
        duration,
        max_duration: max_duration.unwrap_or(d.max_duration),
        max_spacing: max_spacing.unwrap_or(d.max_spacing),
    };
    spec.validate().map_err(py_err)?;
    let solver = solver(rtol, atol, method)?;
    let c = &chain.chain;
    let res = py
        .detach(|| run_sweep(c, None, &solver, &spec))
        .map_err(py_err)?;
    let out = dict_of(py, &res)?;
    let paths = PyList::empty(py);
    for (p, m) in res.paths.iter().zip(&res.members) {
        let item = dict_of(py, p)?;
        item.set_item("t", arr(py, m.path.t.clone()))?;
        item.set_item("x", arr(py, m.path.x.clone()))?;
        item.set_item("y", arr(py, m.path.y.clone()))?;
        item.set_item("phi", arr(py, m.path.phi.clone()))?;
        paths.append(item)?;
    }
    out.set_item("paths", paths)?;
    out.set_item("torques", res.torques.clone())?;
    out.set_item("starts", to_py(py, &res.starts)?)?;
    out.set_item("crossing_noise", res.crossing_noise)?;
    out.set_item("spec", to_py(py, &spec)?)?;
    Ok(out)
}

/// Coverage of the ideal workspace by the reachable sets of start sets
/// (paper Fig. 4), as `hfm workspace --json` reports it: `sets` (each set's
/// coverage and its starts'), `grid`, `cell_size`, `disk_radius`, `torques`,
/// `converged`, `symmetry`, `method`, `method_description`, `starts`, the
/// `spec` that ran, and the last set's rasters: `raster` (grid x grid, row j
/// = y from the bottom, column i = x from the left) and `polar_raster`
/// (radii x angles, angles from -y counter-clockwise). `start_sets_deg`: a
/// list of start sets, each a list of angles (deg); `torque_range` (N m) or
/// `torques`. `None` keeps the CLI's default (the three sets of Fig. 4).
#[pyfunction]
#[pyo3(signature = (chain, start_sets_deg=None, torque_range=None, torques=None, grid=None,
                    tolerance_cells=None, max_torques=None, max_duration=None, polar_size=None,
                    rtol=None, atol=None, method=None))]
#[allow(clippy::too_many_arguments)]
pub fn coverage<'py>(
    py: Python<'py>,
    chain: &Chain,
    start_sets_deg: Option<Vec<Vec<f64>>>,
    torque_range: Option<(f64, f64)>,
    torques: Option<Vec<f64>>,
    grid: Option<usize>,
    tolerance_cells: Option<f64>,
    max_torques: Option<usize>,
    max_duration: Option<f64>,
    polar_size: Option<(usize, usize)>,
    rtol: Option<f64>,
    atol: Option<f64>,
    method: Option<&str>,
) -> PyResult<Bound<'py, PyDict>> {
    let d = CoverageSpec::default();
    let torques = match (torques, torque_range) {
        (Some(_), Some(_)) => {
            return Err(PyValueError::new_err("torques and torque_range: give one"))
        }
        (Some(v), None) => TorqueSpec::List(v),
        (None, Some((lo, hi))) => TorqueSpec::Range { lo, hi },
        (None, None) => d.torques,
    };
    let spec = CoverageSpec {
        start_sets_deg: start_sets_deg.unwrap_or(d.start_sets_deg),
        torques,
        grid: grid.unwrap_or(d.grid),
        tolerance_cells: tolerance_cells.unwrap_or(d.tolerance_cells),
        max_torques: max_torques.unwrap_or(d.max_torques),
        max_duration: max_duration.unwrap_or(d.max_duration),
        polar_size: polar_size.unwrap_or(d.polar_size),
    };
    spec.validate().map_err(py_err)?;
    let solver = solver(rtol, atol, method)?;
    let c = &chain.chain;
    let res = py
        .detach(|| run_coverage(c, None, &solver, &spec))
        .map_err(py_err)?;
    let out = dict_of(py, &res)?;
    out.set_item("starts", to_py(py, &res.starts)?)?;
    out.set_item("raster_set", res.raster_set)?;
    let r = &res.raster;
    let cells: Vec<bool> = r.cells.clone();
    out.set_item(
        "raster",
        PyArray1::from_vec(py, cells).reshape([r.size, r.size])?,
    )?;
    let (nr, nphi) = spec.polar_size;
    out.set_item(
        "polar_raster",
        PyArray1::from_vec(py, r.polar(nr, nphi)).reshape([nr, nphi])?,
    )?;
    out.set_item("spec", to_py(py, &spec)?)?;
    Ok(out)
}

//! Files from Python, read and written by hfm-io as the CLI does: scenario
//! files (TOML, `--scenario`), motion-capture recordings (CSV or C3D, `hfm
//! identify`) and the MuJoCo/URDF export (`hfm export`).

use crate::{arr, py_err, Chain};
use hfm_io::{CsvOptions, Units};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;

pub(crate) fn io_err(e: hfm_io::Error) -> PyErr {
    PyValueError::new_err(e.to_string())
}

/// A scenario file (the CLI's `--scenario`) over the defaults: the chain,
/// with its pegs (`[[obstacle]]`, `[contact]`), the start (`theta0`,
/// `omega0`, rad and rad/s per link), the torque (N m) and the solver
/// (`method`, `rtol`, `atol`).
#[pyfunction]
pub fn load_scenario<'py>(
    py: Python<'py>,
    path: std::path::PathBuf,
) -> PyResult<Bound<'py, PyDict>> {
    let file = hfm_io::load_scenario(&path).map_err(io_err)?;
    let s = file.to_scenario(&path).map_err(io_err)?;
    let chain = hfm_core::Chain::new(&s.chain)
        .and_then(|c| c.with_obstacles(&s.obstacles, s.contact))
        .map_err(py_err)?;
    let start = hfm_core::State::from_lists(chain.links(), &s.theta0, &s.omega0).map_err(py_err)?;
    let d = PyDict::new(py);
    d.set_item(
        "chain",
        Chain {
            params: s.chain.clone(),
            chain,
        },
    )?;
    d.set_item("theta0", start.theta)?;
    d.set_item("omega0", start.omega)?;
    d.set_item("torque", s.torque)?;
    d.set_item("method", s.solver.method.name())?;
    d.set_item("rtol", s.solver.tol.rtol)?;
    d.set_item("atol", s.solver.tol.atol)?;
    Ok(d)
}

/// A motion-capture recording (CSV or C3D by the file's extension) as the
/// CLI's `hfm identify` reads it: `t` (s), `x`, `y` (m, NaN where the marker
/// is missing) of `marker`, the marker `labels`, the `rate` (Hz) and the
/// `torque` column (N m) if `torque_column` names one. Pass `(t, x, y)` to
/// `identify`.
#[pyfunction]
#[pyo3(signature = (path, marker="TCP", units="m", time_column=None, x_column=None,
                    y_column=None, torque_column=None, rate=None))]
#[allow(clippy::too_many_arguments)]
pub fn read_recording<'py>(
    py: Python<'py>,
    path: std::path::PathBuf,
    marker: &str,
    units: &str,
    time_column: Option<String>,
    x_column: Option<String>,
    y_column: Option<String>,
    torque_column: Option<String>,
    rate: Option<f64>,
) -> PyResult<Bound<'py, PyDict>> {
    let d = CsvOptions::default();
    let units = match units {
        "m" => Units::Metres,
        "mm" => Units::Millimetres,
        other => {
            return Err(PyValueError::new_err(format!(
                "units = {other:?}: must be 'm' or 'mm'"
            )))
        }
    };
    let opts = CsvOptions {
        time: time_column.unwrap_or(d.time),
        rate,
        x: x_column.unwrap_or(d.x),
        y: y_column.unwrap_or(d.y),
        torque: torque_column,
        label: marker.to_owned(),
        units,
        ..d
    };
    let rec = hfm_io::read_recording(&path, &opts).map_err(io_err)?;
    let m = rec.marker(marker).ok_or_else(|| {
        PyValueError::new_err(format!(
            "{}: no marker {marker:?} (markers: {})",
            path.display(),
            rec.labels().collect::<Vec<_>>().join(", ")
        ))
    })?;
    let out = PyDict::new(py);
    out.set_item("t", arr(py, rec.t.clone()))?;
    out.set_item("x", arr(py, m.x.clone()))?;
    out.set_item("y", arr(py, m.y.clone()))?;
    out.set_item(
        "labels",
        rec.labels().map(str::to_owned).collect::<Vec<_>>(),
    )?;
    out.set_item("rate", rec.rate)?;
    out.set_item("torque", rec.torque.clone().map(|v| arr(py, v)))?;
    Ok(out)
}

/// The chain as a MuJoCo (`format="mjcf"`, the default) or URDF model, the
/// text `hfm export` writes: the start (`theta0`, `omega0`, rad and rad/s)
/// and the motor torque (N m, default the CLI's) go into the MJCF's keyframe
/// and actuator.
#[pyfunction]
#[pyo3(signature = (chain, format="mjcf", torque=None, theta0=None, omega0=None))]
pub fn export(
    chain: &Chain,
    format: &str,
    torque: Option<f64>,
    theta0: Option<&Bound<'_, PyAny>>,
    omega0: Option<&Bound<'_, PyAny>>,
) -> PyResult<String> {
    let tau = torque.unwrap_or(hfm_core::Scenario::default().torque);
    if !tau.is_finite() {
        return Err(PyValueError::new_err(format!(
            "torque = {tau}: must be finite (N m)"
        )));
    }
    let theta0 = theta0.map_or(Ok(vec![0.0]), |v| crate::float_list(v, "theta0"))?;
    let omega0 = omega0.map_or(Ok(vec![0.0]), |v| crate::float_list(v, "omega0"))?;
    let start =
        hfm_core::State::from_lists(chain.chain.links(), &theta0, &omega0).map_err(py_err)?;
    match format {
        "mjcf" => Ok(
            match hfm_core::extensible::ExtensibleChain::of(&chain.chain).map_err(py_err)? {
                Some(ext) => hfm_io::export::to_mjcf_extensible(&ext, &start, tau),
                None => hfm_io::export::to_mjcf(&chain.chain, &start, tau),
            },
        ),
        "urdf" if chain.chain.axial().is_some() => Err(PyValueError::new_err(
            "axial_stiffness: URDF has no springs in its prismatic joints; export extensible \
             links with format=\"mjcf\"",
        )),
        "urdf" if !chain.pegs().is_empty() => Err(PyValueError::new_err(
            "obstacles: URDF describes the robot only, not its surroundings; export the pegs \
             with format=\"mjcf\"",
        )),
        "urdf" => Ok(hfm_io::export::to_urdf(&chain.chain)),
        other => Err(PyValueError::new_err(format!(
            "format = {other:?}: must be \"mjcf\" or \"urdf\""
        ))),
    }
}

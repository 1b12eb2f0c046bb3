//! The studies from Python: the paper's reproduction (the study layer's
//! [`hfm_study::paper::reproduce`], the same call as `hfm paper` makes; the
//! CLI then draws the figures, here the numbers come back) and the rope
//! limit (`hfm converge`).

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
    if let Some(c) = chain {
        c.free_only("paper")?;
    }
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

/// The rope limit (`hfm converge`): a rope of `length` (m) and `mass` (kg)
/// split into each of `splits` links, every TCP path against the finest
/// split's; with `fit_three_links`, a recording of `recording_links` links
/// with marker `noise` (m) fitted by the three-link model. `None` keeps the
/// spec's default, the CLI's (the paper's rig as a rope, splits 2..100,
/// 0.05 N m, 0.3 s, rtol = atol = 1e-7).
#[pyfunction]
#[pyo3(signature = (splits=None, length=None, mass=None, bending_damping=None,
                    base_damping=None, torque=None, duration=None, sample_interval=None,
                    tol=None, fit_three_links=false, recording_links=None, noise=None, seed=None,
                    per_joint=false, bending_stiffness=None))]
#[allow(clippy::too_many_arguments)]
pub fn converge<'py>(
    py: Python<'py>,
    splits: Option<Vec<usize>>,
    length: Option<f64>,
    mass: Option<f64>,
    bending_damping: Option<f64>,
    base_damping: Option<f64>,
    torque: Option<f64>,
    duration: Option<f64>,
    sample_interval: Option<f64>,
    tol: Option<f64>,
    fit_three_links: bool,
    recording_links: Option<usize>,
    noise: Option<f64>,
    seed: Option<u64>,
    per_joint: bool,
    bending_stiffness: Option<f64>,
) -> PyResult<Bound<'py, PyDict>> {
    use hfm_core::analysis::converge::Rope;
    use hfm_core::analysis::converge_spec::{run_converge, ConvergeSpec, ThreeLinkOptions};
    let d = ConvergeSpec::default();
    let t = ThreeLinkOptions::default();
    let mut solver = d.solver;
    if let Some(tol) = tol {
        solver.tol.rtol = tol;
        solver.tol.atol = tol;
    }
    let spec = ConvergeSpec {
        rope: Rope {
            length: length.unwrap_or(d.rope.length),
            mass: mass.unwrap_or(d.rope.mass),
            bending_damping: bending_damping.unwrap_or(d.rope.bending_damping),
            base_damping: base_damping.unwrap_or(d.rope.base_damping),
            bending_stiffness: bending_stiffness.unwrap_or(d.rope.bending_stiffness),
        },
        splits: splits.unwrap_or(d.splits),
        torque: torque.unwrap_or(d.torque),
        duration: duration.unwrap_or(d.duration),
        sample_interval: sample_interval.unwrap_or(d.sample_interval),
        solver,
        three_link: fit_three_links.then(|| ThreeLinkOptions {
            recording_links: recording_links.unwrap_or(t.recording_links),
            noise: noise.unwrap_or(t.noise),
            seed: seed.unwrap_or(t.seed),
            per_joint,
        }),
    };
    let r = py
        .detach(|| run_converge(&spec, || {}))
        .map_err(crate::py_err)?;
    let out = PyDict::new(py);
    out.set_item("splits", r.splits.clone())?;
    out.set_item("finest", r.finest)?;
    out.set_item("rows", to_py(py, &r.rows)?)?;
    out.set_item("three_link_fit", to_py(py, &r.three_link_fit)?)?;
    Ok(out)
}

/// A design study (`hfm design`): `grid` is a dict of
/// `hfm_study::design::DesignGrid`'s keys (`links`, `total_length`,
/// `total_mass`, `profile` ('uniform', 'tapered', 'tip-heavy'), `damping`,
/// `torque_limit`, `coverage_grid`, `max_torques`, `runs`, `seed`, `target`),
/// a key left out keeps its default. Returns `rows` (one dict per design, the
/// CLI's CSV columns), `pareto` (per row) and `front` (row indices, largest
/// coverage first). `shard=(i, n)` returns the part of designs k with
/// k % n == i; `parts=[...]` merges them (see `hfm.distributed.design`).
#[pyfunction]
#[pyo3(signature = (grid=None, shard=None, parts=None))]
pub fn design<'py>(
    py: Python<'py>,
    grid: Option<&Bound<'py, PyAny>>,
    shard: Option<(usize, usize)>,
    parts: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyAny>> {
    use hfm_core::analysis::shard::Item;
    use hfm_core::analysis::Shard;
    use hfm_study::design::{design_merged, design_part, DesignGrid, DesignRow};
    let grid: DesignGrid = match grid {
        None => DesignGrid::default(),
        Some(g) => {
            let text: String = py.import("json")?.call_method1("dumps", (g,))?.extract()?;
            serde_json::from_str(&text).map_err(|e| PyValueError::new_err(format!("grid: {e}")))?
        }
    };
    grid.validate().map_err(crate::py_err)?;
    let study = crate::shards::study_of(&grid);
    let designs = grid.designs().len();
    use crate::shards::Request;
    let items: Vec<Item<DesignRow>> = match crate::shards::request(shard, parts)? {
        Request::Shard(s) => {
            let part = py
                .detach(|| design_part(&grid, s, &|| {}))
                .map_err(crate::py_err)?;
            return crate::shards::part_to_py(py, "design", study, s, designs, part);
        }
        Request::Parts(p) => crate::shards::items_of(py, p, "design", &study)?,
        Request::Whole => py
            .detach(|| design_part(&grid, Shard::WHOLE, &|| {}))
            .map_err(crate::py_err)?,
    };
    let r = py
        .detach(|| design_merged(&grid, items))
        .map_err(crate::py_err)?;
    let out = serde_json::json!({ "rows": r.records(), "pareto": r.pareto, "front": r.front });
    crate::to_py(py, &out)
}

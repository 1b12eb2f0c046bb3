//! `hfm.plan`: a torque that switches once to bring the TCP through a target,
//! as `hfm plan` computes it (the same core call, [`run_plan`], and defaults).

use crate::{py_err, solver_options, to_py, Chain};
use hfm_core::analysis::plan::{run_plan_coverage, Objective, PlanOptions, PlanShape};
use hfm_core::analysis::{CoverageSpec, TorqueSpec};
use hfm_core::control::plan::{run_plan_study, PlanMonteCarloSpec};
use hfm_core::State;
use numpy::PyArrayMethods;
use pyo3::prelude::*;

/// Torque plans (two segments by default: `tau_1` until a switching time on
/// the 250 Hz grid, then `tau_2`; `segments` 1 to 8) whose TCP path from rest at 0 passes through `target` (m). `None`
/// keeps the CLI's default. Returns `hfm plan --json`'s figures: `target`,
/// `reachable`, `segments` (start, end s; torque N m) of the earliest plan,
/// its `passage_time` (s) and `miss_distance` (m, re-simulated at rtol
/// 1e-12), every plan found (`plans`, each with its `peak_torque` and TCP
/// `speed` at the target), or `unreachable` with the `nearest` passage.
/// `objective`: `"time"` (the earliest passage), `"peak"` (the smallest peak
/// torque) or `"speed"` (the lowest TCP speed at the target) chooses the plan.
/// `max_speed` (m/s) keeps only plans passing the target at most that fast,
/// `max_path_speed` (m/s) those whose TCP is never faster on the way.
/// `horizon` (s): the latest passage sought; by default the time objective
/// deepens it from 2 x `switch_step` until a plan passes within it (the
/// result's `horizon`), `all=True` searches the whole paths instead.
/// `segments` 4..8 (or more than `grid_segments`: default 3 for the time
/// objective, 2 for the others) continues the grid's best plans one
/// segment at a time.
/// `random_firsts` adds that many random first torques (seeded by
/// `search_seed`) to the grid's.
/// `ramp` (s, a multiple of 1/250 s) smooths every switch into a
/// raised-cosine staircase on the control grid.
/// `tune_gains=True` (with `closed=True`) chooses the tracking gains for the
/// plan on tuning plants of another seed first (`gain_tuning`).
#[pyfunction]
#[pyo3(signature = (chain, target, torque_range=None, first_grid=None, switch_step=None,
                    max_switch=None, bracket_count=None, objective=None, segments=None, runs=None,
                    closed=false,
                    seed=None, rtol=None, atol=None, method="auto", max_speed=None,
                    horizon=None, all=false, tune_gains=false, max_path_speed=None,
                    grid_segments=None, ramp=None, random_firsts=None, search_seed=None))]
#[allow(clippy::too_many_arguments)]
pub fn plan<'py>(
    py: Python<'py>,
    chain: &Chain,
    target: (f64, f64),
    torque_range: Option<(f64, f64)>,
    first_grid: Option<usize>,
    switch_step: Option<f64>,
    max_switch: Option<f64>,
    bracket_count: Option<usize>,
    objective: Option<&str>,
    segments: Option<usize>,
    runs: Option<usize>,
    closed: bool,
    seed: Option<u64>,
    rtol: Option<f64>,
    atol: Option<f64>,
    method: &str,
    max_speed: Option<f64>,
    horizon: Option<f64>,
    all: bool,
    tune_gains: bool,
    max_path_speed: Option<f64>,
    grid_segments: Option<usize>,
    ramp: Option<f64>,
    random_firsts: Option<usize>,
    search_seed: Option<u64>,
) -> PyResult<Bound<'py, PyAny>> {
    let c = &chain.chain;
    let mut o = PlanOptions {
        max_speed,
        max_path_speed,
        horizon,
        ramp,
        ..PlanOptions::default()
    };
    o.deepen = o.deepen && !all;
    o.reach.torque_range = torque_range.unwrap_or(o.reach.torque_range);
    o.first_grid = first_grid.unwrap_or(o.first_grid);
    o.random_firsts = random_firsts.unwrap_or(o.random_firsts);
    o.search_seed = search_seed.unwrap_or(o.search_seed);
    o.switch_step = switch_step.unwrap_or(o.switch_step);
    o.max_switch = max_switch.unwrap_or(o.max_switch);
    o.reach.grid = bracket_count.unwrap_or(o.reach.grid);
    o.segments = segments.unwrap_or(o.segments);
    o.grid_segments = grid_segments.or(o.grid_segments);
    if let Some(name) = objective {
        o.objective = Objective::parse(name).ok_or_else(|| {
            pyo3::exceptions::PyValueError::new_err(format!(
                "objective {name:?}: must be \"time\", \"peak\" or \"speed\""
            ))
        })?;
    }
    o.reach.solver = solver_options(rtol, atol, method)?;
    let start = State::straight(c.links(), 0.0);
    let mc = runs.map(|runs| PlanMonteCarloSpec {
        runs,
        closed,
        tune_gains,
        seed: seed.unwrap_or(0),
        ..PlanMonteCarloSpec::default()
    });
    let run = py
        .detach(|| run_plan_study(c, &start, [target.0, target.1], &o, mc.as_ref()))
        .map_err(py_err)?;
    to_py(py, &run)
}

/// What K-segment torque plans cover (`hfm workspace --segments K --json`,
/// the same core call [`run_plan_coverage`] and defaults): `sets` (each
/// set's `coverage` by the plans, `single` by constant torques, and the
/// nearest covered cells to the axis, m), `shape`, `switch_states`, `paths`,
/// `truncated_paths`, `converged`, `symmetry`, and the last set's `raster`
/// (grid x grid, row j = y from the bottom). `None` keeps the CLI's default.
#[pyfunction]
#[pyo3(signature = (chain, segments=2, start_sets_deg=None, torque_range=None, grid=None,
                    tolerance_cells=None, max_torques=None, first_grid=None, switch_step=None,
                    max_switch=None, max_last=None, last_floor=None, robust=false, rtol=None,
                    atol=None, method="auto"))]
#[allow(clippy::too_many_arguments)]
pub fn plan_coverage<'py>(
    py: Python<'py>,
    chain: &Chain,
    segments: usize,
    start_sets_deg: Option<Vec<Vec<f64>>>,
    torque_range: Option<(f64, f64)>,
    grid: Option<usize>,
    tolerance_cells: Option<f64>,
    max_torques: Option<usize>,
    first_grid: Option<usize>,
    switch_step: Option<f64>,
    max_switch: Option<f64>,
    max_last: Option<f64>,
    last_floor: Option<f64>,
    robust: bool,
    rtol: Option<f64>,
    atol: Option<f64>,
    method: &str,
) -> PyResult<Bound<'py, PyAny>> {
    let d = CoverageSpec::default();
    let spec = CoverageSpec {
        start_sets_deg: start_sets_deg.unwrap_or(d.start_sets_deg),
        torques: torque_range.map_or(d.torques, |(lo, hi)| TorqueSpec::Range { lo, hi }),
        grid: grid.unwrap_or(d.grid),
        tolerance_cells: tolerance_cells.unwrap_or(d.tolerance_cells),
        max_torques: max_torques.unwrap_or(d.max_torques),
        ..d
    };
    let s = PlanShape::default();
    let shape = PlanShape {
        segments,
        first_grid: first_grid.unwrap_or(s.first_grid),
        switch_step: switch_step.unwrap_or(s.switch_step),
        max_switch: max_switch.unwrap_or(s.max_switch),
        max_last: max_last.unwrap_or(s.max_last),
        last_floor: last_floor.unwrap_or(s.last_floor),
        robust,
    };
    let solver = solver_options(rtol, atol, method)?;
    let c = &chain.chain;
    let res = py
        .detach(|| run_plan_coverage(c, None, &solver, &spec, &shape, &|| {}))
        .map_err(py_err)?;
    let out = to_py(py, &res)?;
    let r = &res.raster;
    out.set_item(
        "raster",
        numpy::PyArray1::from_vec(py, r.cells.clone()).reshape([r.size, r.size])?,
    )?;
    Ok(out)
}

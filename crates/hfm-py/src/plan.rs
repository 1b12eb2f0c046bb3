//! `hfm.plan`: a torque that switches once to bring the TCP through a target,
//! as `hfm plan` computes it (the same core call, [`run_plan`], and defaults).

use crate::{py_err, solver_options, to_py, Chain};
use hfm_core::analysis::plan::{run_plan, PlanOptions};
use hfm_core::State;
use pyo3::prelude::*;

/// Two-segment plans (`tau_1` until a switching time on the 250 Hz grid, then
/// `tau_2`) whose TCP path from rest at 0 passes through `target` (m). `None`
/// keeps the CLI's default. Returns `hfm plan --json`'s figures: `target`,
/// `reachable`, `segments` (start, end s; torque N m) of the earliest plan,
/// its `passage_time` (s) and `miss_distance` (m, re-simulated at rtol
/// 1e-12), every plan found (`plans`), or `unreachable` with the `nearest`
/// passage.
#[pyfunction]
#[pyo3(signature = (chain, target, torque_range=None, first_grid=None, switch_step=None,
                    max_switch=None, bracket_count=None, rtol=None, atol=None, method="auto"))]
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
    rtol: Option<f64>,
    atol: Option<f64>,
    method: &str,
) -> PyResult<Bound<'py, PyAny>> {
    let c = &chain.chain;
    let mut o = PlanOptions::default();
    o.reach.torque_range = torque_range.unwrap_or(o.reach.torque_range);
    o.first_grid = first_grid.unwrap_or(o.first_grid);
    o.switch_step = switch_step.unwrap_or(o.switch_step);
    o.max_switch = max_switch.unwrap_or(o.max_switch);
    o.reach.grid = bracket_count.unwrap_or(o.reach.grid);
    o.reach.solver = solver_options(rtol, atol, method)?;
    let start = State::straight(c.links(), 0.0);
    let run = py
        .detach(|| run_plan(c, &start, [target.0, target.1], &o))
        .map_err(py_err)?;
    to_py(py, &run)
}

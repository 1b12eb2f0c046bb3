//! `hfm.reach_batch`: a batch of targets (`hfm reach --targets`), its
//! shards and their merge, on the core's `reach_batch`.

use crate::shards::Request;
use crate::{py_err, solver_options, Chain};
use hfm_core::analysis::reach::ReachRun;
use hfm_core::analysis::reach_batch::{reach_batch_merged, reach_batch_part, TargetRow};
use hfm_core::analysis::shard::Item;
use hfm_core::analysis::Shard;
use pyo3::prelude::*;

/// Every target of `targets` ((x, y) in m) searched as `reach` searches
/// one (the same starts, range and solver for all): `rows` (one dict per
/// target, the columns of `hfm reach --targets -o`: index, x, y, r,
/// angle_deg, reachable, solutions, start, torque, time, phi_deg,
/// radial_miss, verify_miss, nearest_x, nearest_y, nearest_distance),
/// `count`, `reached`. `shard=(i, n)` returns the part of targets k with
/// k % n == i (a plain dict), `parts=[...]` merges them.
#[pyfunction]
#[pyo3(signature = (chain, targets, torque_range=None, starts_deg=vec![0.0],
                    max_duration=None, rtol=None, atol=None, method="auto", grid=None,
                    shard=None, parts=None))]
#[allow(clippy::too_many_arguments)]
pub fn reach_batch<'py>(
    py: Python<'py>,
    chain: &Chain,
    targets: Vec<[f64; 2]>,
    torque_range: Option<(f64, f64)>,
    starts_deg: Vec<f64>,
    max_duration: Option<f64>,
    rtol: Option<f64>,
    atol: Option<f64>,
    method: &str,
    grid: Option<usize>,
    shard: Option<(usize, usize)>,
    parts: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyAny>> {
    let c = &chain.chain;
    let states = crate::starts_deg(c, &starts_deg)?;
    let points = targets;
    let first = points.first().copied().unwrap_or([0.0, 0.0]);
    let options = (torque_range, max_duration, grid);
    let spec = crate::reach_spec(first, options, solver_options(rtol, atol, method)?);
    let search = (&spec.options, spec.prefer, spec.verify);
    let study = crate::shards::study_of(&(c, &states, search, &points));
    let runs: Vec<ReachRun> = match crate::shards::request(shard, parts)? {
        Request::Shard(s) => {
            let part = py
                .detach(|| reach_batch_part(c, &states, &spec, &points, s, &|| {}))
                .map_err(py_err)?;
            return crate::shards::part_to_py(py, "reach", study, s, points.len(), part);
        }
        Request::Parts(p) => {
            let items: Vec<Item<ReachRun>> = crate::shards::items_of(py, p, "reach", &study)?;
            reach_batch_merged(points.len(), items).map_err(py_err)?
        }
        Request::Whole => py
            .detach(|| reach_batch_part(c, &states, &spec, &points, Shard::WHOLE, &|| {}))
            .map_err(py_err)?
            .into_iter()
            .map(|i| i.value)
            .collect(),
    };
    let rows: Vec<TargetRow> = (points.iter().zip(&runs).enumerate())
        .map(|(i, (p, r))| TargetRow::of(i, *p, r))
        .collect();
    let reached = rows.iter().filter(|r| r.reachable).count();
    let out = serde_json::json!({ "rows": rows, "count": rows.len(), "reached": reached });
    crate::to_py(py, &out)
}

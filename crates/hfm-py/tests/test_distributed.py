"""Shards of a Monte-Carlo study through Python: parts as plain data, merged
in process, over local processes, a Dask LocalCluster with two workers and
(when installed) Ray; the merged study is the whole one, bit for bit."""

import json
import os

import numpy as np
import pytest

import hfm
import hfm.distributed as hd

CHAIN = {"links": 3}
STUDY = {"runs": 9, "seed": 5, "target": (0.1, 0.0)}


def same(a, b, where="study"):
    """Every number equal, NaN to NaN."""
    assert type(a) is type(b) or isinstance(a, (int, float)) and isinstance(b, (int, float)), where
    if isinstance(a, dict):
        assert a.keys() == b.keys(), where
        for k in a:
            same(a[k], b[k], f"{where}.{k}")
    elif isinstance(a, np.ndarray):
        np.testing.assert_array_equal(a, b, err_msg=where)
    elif isinstance(a, float) and np.isnan(a):
        assert np.isnan(b), where
    else:
        assert a == b, where


@pytest.fixture(scope="module")
def whole():
    return hfm.montecarlo(hfm.Chain(**CHAIN), **STUDY)


def test_parts_merged_in_process_are_the_whole_study(whole):
    chain = hfm.Chain(**CHAIN)
    for n in (1, 2, 4, 11):
        parts = [hfm.montecarlo(chain, **STUDY, shard=(i, n)) for i in reversed(range(n))]
        # Plain data: the parts survive a trip through JSON text unchanged.
        parts = [json.loads(json.dumps(p)) for p in parts]
        assert {p["shard"]["index"] for p in parts} == set(range(n))
        assert sum(len(p["results"]) for p in parts) == STUDY["runs"]
        same(hfm.montecarlo(chain, **STUDY, parts=parts), whole, f"{n} shards")
    assert whole["max_spread"] > 1e-4


def test_parts_that_are_not_one_whole_study_are_refused():
    chain = hfm.Chain(**CHAIN)
    p = [hfm.montecarlo(chain, **STUDY, shard=(i, 3)) for i in range(3)]
    with pytest.raises(ValueError, match="1 of the 3 shards is missing: 1/3"):
        hfm.montecarlo(chain, **STUDY, parts=[p[0], p[2]])
    with pytest.raises(ValueError, match="shard 0/3 is given twice"):
        hfm.montecarlo(chain, **STUDY, parts=[p[0], p[0], p[1], p[2]])
    with pytest.raises(ValueError, match="other inputs"):
        hfm.montecarlo(chain, **{**STUDY, "seed": 6}, parts=p)
    with pytest.raises(ValueError, match="not both"):
        hfm.montecarlo(chain, **STUDY, shard=(0, 3), parts=p)
    with pytest.raises(ValueError, match="shard"):
        hfm.montecarlo(chain, **STUDY, shard=(3, 3))
    with pytest.raises(ValueError, match="backend"):
        hd.montecarlo(CHAIN, shards=2, backend="mpi", **STUDY)
    with pytest.raises(ValueError, match="shards"):
        hd.montecarlo(CHAIN, shards=0, **STUDY)


def test_local_processes_give_the_whole_study(whole):
    same(hd.montecarlo(CHAIN, shards=3, backend="local", workers=2, **STUDY), whole)


def test_a_dask_local_cluster_of_two_workers_gives_the_whole_study(whole):
    if not os.environ.get("HFM_DASK_REQUIRED"):
        pytest.importorskip("dask.distributed")
    from dask.distributed import Client, LocalCluster

    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cluster:
        with Client(cluster) as client:
            merged = hd.montecarlo(CHAIN, shards=4, backend="dask", client=client, **STUDY)
            # The same through the scheduler's address.
            again = hd.montecarlo(CHAIN, shards=3, backend="dask", client=cluster.scheduler_address, **STUDY)
    same(merged, whole)
    same(again, whole)


def test_ray_gives_the_whole_study(whole):
    pytest.importorskip("ray")
    same(hd.montecarlo(CHAIN, shards=3, backend="ray", **STUDY), whole)


GRID = {"links": [2, 3], "profile": ["uniform", "tip-heavy"], "runs": 4, "coverage_grid": 40}


def test_a_design_study_on_a_dask_local_cluster_is_the_whole_study():
    if not os.environ.get("HFM_DASK_REQUIRED"):
        pytest.importorskip("dask.distributed")
    whole = hfm.design(GRID)
    assert len(whole["rows"]) == 4 and whole["front"]
    parts = [json.loads(json.dumps(hfm.design(GRID, shard=(i, 3)))) for i in range(3)]
    same(hfm.design(GRID, parts=parts), whole)
    same(hd.design(GRID, shards=4, backend="dask", workers=2), whole)
    same(hd.design(GRID, shards=2, backend="local", workers=2), whole)


def test_the_design_study_matches_the_cli(tmp_path):
    import subprocess

    binary = os.environ.get("HFM_BIN")
    if not binary:
        pytest.skip("no hfm binary: set HFM_BIN")
    out = subprocess.run(
        [binary, "design", "--links", "2,3", "--profile", "uniform,tip-heavy", "--runs", "4",
         "--coverage-grid", "40", "--json"],
        check=True, capture_output=True, text=True,
    )
    cli = json.loads(out.stdout)
    py = hfm.design(GRID)
    assert [r["index"] for r in cli["front"]] == py["front"]
    for a, b in zip(cli["rows"], py["rows"]):
        b = dict(b)
        assert b.pop("pareto") == (b["index"] in py["front"])
        same(a, b)


def test_a_bad_grid_is_named():
    with pytest.raises(ValueError, match="grid: unknown field `link`"):
        hfm.design({"link": [3]})
    with pytest.raises(ValueError, match="links"):
        hfm.design({"links": [0]})


def test_a_batch_of_targets_over_the_backends_is_the_whole_batch():
    targets = [(0.05, -0.1), (0.05, 0.1), (-0.1, -0.05), (0.02, -0.12), (0.6, 0.0)]
    whole = hfm.reach_batch(hfm.Chain(**CHAIN), targets)
    assert whole["reached"] == 3
    same(hd.reach_batch(CHAIN, targets, shards=3, backend="local", workers=2), whole)
    try:
        import dask.distributed  # noqa: F401
    except ImportError:
        if os.environ.get("HFM_DASK_REQUIRED"):
            raise
        pytest.skip("dask.distributed is not installed")
    same(hd.reach_batch(CHAIN, targets, shards=4, backend="dask", workers=2), whole)

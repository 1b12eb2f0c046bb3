"""Side-by-side timing of one Monte-Carlo study in process and in shards over
local processes and a Dask LocalCluster (README, "Studies in shards").

    RAYON_NUM_THREADS=1 .venv-ci/bin/python scripts/bench_distributed.py [RUNS]

Prints the wall time of each and checks that every merged study equals the
whole one (max_spread and the bands, bit for bit)."""

import sys
import time

import numpy as np

import hfm
import hfm.distributed as hd


def timed(label, f, whole=None):
    t = time.perf_counter()
    r = f()
    dt = time.perf_counter() - t
    same = "" if whole is None else f", equal to the whole study: {np.array_equal(r['spread'], whole['spread'], equal_nan=True) and r['max_spread'] == whole['max_spread']}"
    print(f"{label}: {dt:.2f} s{same}")
    return r


def main():
    from dask.distributed import Client, LocalCluster

    runs = int(sys.argv[1]) if len(sys.argv) > 1 else 2000
    study = {"runs": runs, "seed": 1}
    whole = timed(f"whole, {runs} runs, one process", lambda: hfm.montecarlo(hfm.Chain(links=3), **study))
    timed("local, 2 processes, 8 shards", lambda: hd.montecarlo({"links": 3}, shards=8, backend="local", workers=2, **study), whole)
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cluster:
        with Client(cluster) as client:
            for shards in (2, 8):
                timed(f"dask LocalCluster, 2 workers, {shards} shards",
                      lambda: hd.montecarlo({"links": 3}, shards=shards, backend="dask", client=client, **study), whole)


if __name__ == "__main__":
    main()

"""Throughput of a design study: the plain CLI against Dask with 1 and 2
workers (README, "Design studies").

    .venv-ci/bin/python scripts/bench_design.py target/release/hfm

The study: 4 chain lengths x 3 mass profiles x 2 dampings = 24 designs."""

import os
import subprocess
import sys
import time

import hfm.distributed as hd

GRID = {"links": [2, 3, 4, 5], "profile": ["uniform", "tapered", "tip-heavy"], "damping": [1e-4, 3e-4]}
FLAGS = ["--links", "2,3,4,5", "--profile", "uniform,tapered,tip-heavy", "--damping", "1e-4,3e-4"]


def main():
    from dask.distributed import Client, LocalCluster

    n = 4 * 3 * 2
    t = time.perf_counter()
    subprocess.run([sys.argv[1], "design", *FLAGS, "--json"], check=True, capture_output=True)
    cli = time.perf_counter() - t
    print(f"CLI, one process, 2 threads: {cli:.1f} s ({60 * n / cli:.1f} designs/min)")
    os.environ["RAYON_NUM_THREADS"] = "1"
    for workers in (1, 2):
        with LocalCluster(n_workers=workers, threads_per_worker=1, processes=True, dashboard_address=None) as c:
            with Client(c) as client:
                t = time.perf_counter()
                hd.design(GRID, shards=n, backend="dask", client=client)
                dt = time.perf_counter() - t
                print(f"Dask, {workers} worker(s) of 1 thread, {n} shards: {dt:.1f} s ({60 * n / dt:.1f} designs/min)")


if __name__ == "__main__":
    main()

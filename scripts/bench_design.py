"""Throughput of a design study: the plain CLI against Dask with 1 and 2
workers (README, "Design studies").

    .venv-ci/bin/python scripts/bench_design.py target/release/hfm [24|100]

The studies: 24 designs (4 chain lengths x 3 mass profiles x 2 dampings) or
100 designs (4 chain lengths x 5 dampings x 5 torque limits, uniform
masses). One work item per design: Dask runs one design per task, the CLI
one process over every design on all cores."""

import os
import subprocess
import sys
import time

import hfm.distributed as hd

STUDIES = {
    24: {"links": [2, 3, 4, 5], "profile": ["uniform", "tapered", "tip-heavy"],
         "damping": [1e-4, 3e-4]},
    100: {"links": [2, 3, 4, 5], "damping": [1e-4, 2e-4, 3e-4, 5e-4, 1e-3],
          "torque_limit": [0.2, 0.25, 0.3, 0.35, 0.4]},
}


def flags(grid):
    out = []
    for k, v in grid.items():
        out += ["--" + k.replace("_", "-"), ",".join(str(x) for x in v)]
    return out


def main():
    from dask.distributed import Client, LocalCluster

    n = int(sys.argv[2]) if len(sys.argv) > 2 else 24
    grid = STUDIES[n]
    t = time.perf_counter()
    subprocess.run([sys.argv[1], "design", *flags(grid), "--json"], check=True, capture_output=True)
    cli = time.perf_counter() - t
    print(f"CLI, one process, 2 threads: {cli:.1f} s ({60 * n / cli:.1f} designs/min)", flush=True)
    os.environ["RAYON_NUM_THREADS"] = "1"
    for workers in (1, 2):
        with LocalCluster(n_workers=workers, threads_per_worker=1, processes=True, dashboard_address=None) as c:
            with Client(c) as client:
                t = time.perf_counter()
                hd.design(grid, shards=n, backend="dask", client=client)
                dt = time.perf_counter() - t
                print(f"Dask, {workers} worker(s) of 1 thread, {n} shards: {dt:.1f} s "
                      f"({60 * n / dt:.1f} designs/min; {workers}-worker ideal from the CLI: "
                      f"{cli * 2 / workers:.1f} s)", flush=True)


if __name__ == "__main__":
    main()

"""Parity of the analyses: `hfm.sweep` and `hfm.coverage` build the core's
SweepSpec and CoverageSpec from keyword arguments and make the library call
`hfm sweep` and `hfm workspace` make, so every number of the CLI's `--json`
comes back exactly (==, not approx), on the defaults and on non-default cases.

Needs the workspace binary: HFM_BIN, or target/debug/hfm or target/release/hfm
(skipped when none is found).
"""

import csv
import json
import os
import subprocess
from pathlib import Path

import pytest

import hfm

ROOT = Path(__file__).resolve().parents[3]


def hfm_bin():
    candidates = [os.environ.get("HFM_BIN")] + [
        str(ROOT / "target" / p / "hfm") for p in ("debug", "release")
    ]
    for c in candidates:
        if c and os.path.isfile(c) and os.access(c, os.X_OK):
            return c
    pytest.skip("no hfm binary: set HFM_BIN or run `cargo build -p hfm-cli`")


def cli_json(*args, cwd=None):
    out = subprocess.run([hfm_bin(), *args, "--json"], check=True, capture_output=True,
                         text=True, cwd=cwd)
    return json.loads(out.stdout)


@pytest.mark.parametrize(
    "cli_args, kwargs",
    [
        ([], {}),
        (["--count", "6", "--torque-range", "-0.1,0.1", "--starts", "0,90",
          "--max-spacing", "5e-4", "--max-duration", "30"],
         dict(count=6, torque_range=(-0.1, 0.1), starts_deg=[0, 90], max_spacing=5e-4,
              max_duration=30.0)),
        (["--torques", "0.09,-0.03,0.05,0", "--duration", "0.08"],
         dict(torques=[0.09, -0.03, 0.05, 0.0], duration=0.08)),
        (["--torque-range", "0.01,0.2", "--count", "5", "--spacing", "log", "--rtol", "1e-9"],
         dict(torque_range=(0.01, 0.2), count=5, spacing="log", rtol=1e-9)),
    ],
)
def test_sweep_parity_with_the_cli(cli_args, kwargs):
    cli = cli_json("sweep", *cli_args)
    py = hfm.sweep(hfm.Chain(), **kwargs)
    assert py["crossings"] == cli["crossings"]
    assert py["non_intersecting_window"] == cli["non_intersecting_window"]
    assert len(py["paths"]) == len(cli["paths"]) > 0
    for p, c in zip(py["paths"], cli["paths"]):
        assert {k: p[k] for k in c} == c
        assert len(p["t"]) == len(p["x"]) == len(p["phi"]) == c["samples"]
    par = cli["parameters"]
    assert py["torques"] == par["torques"]
    assert py["starts"] == par["starts"]
    assert py["crossing_noise"] == par["crossing_noise"]
    for key in ("duration", "max_duration", "max_spacing"):
        assert py["spec"].get(key) == par[key], key
    [(kind, torques)] = py["spec"]["torques"].items()
    expected = {"kind": kind, **torques} if kind == "range" else {"kind": kind}
    assert par["torque_set"] == expected
    if kind == "list":
        assert torques == par["torques"]


COVERAGE_KEYS = ("sets", "grid", "cell_size", "disk_radius", "torques_evaluated", "torques",
                 "converged", "symmetry", "method", "method_description")


@pytest.mark.parametrize(
    "cli_args, kwargs",
    [
        ([], {}),
        (["--starts", "0,90", "--torque-range", "-0.2,0.2", "--grid", "80",
          "--polar-size", "20,36"],
         dict(start_sets_deg=[[0, 90]], torque_range=(-0.2, 0.2), grid=80,
              polar_size=(20, 36))),
        (["--starts", "0", "--starts", "45,225,0", "--torques", "-0.09,-0.02,0.02,0.09",
          "--grid", "60", "--tolerance-cells", "3", "--max-torques", "300",
          "--max-duration", "50"],
         dict(start_sets_deg=[[0], [45, 225, 0]], torques=[-0.09, -0.02, 0.02, 0.09],
              grid=60, tolerance_cells=3.0, max_torques=300, max_duration=50.0)),
    ],
)
def test_coverage_parity_with_the_cli(tmp_path, cli_args, kwargs):
    cli = cli_json("workspace", *cli_args, "--raster", "cart.csv", "--polar-raster",
                   "polar.csv", cwd=tmp_path)
    py = hfm.coverage(hfm.Chain(), **kwargs)
    for key in COVERAGE_KEYS:
        assert py[key] == cli[key], key
    par, outputs = cli["parameters"], cli["outputs"]
    assert py["starts"] == par["starts"]
    for key in ("grid", "tolerance_cells", "max_torques", "max_duration"):
        assert py["spec"][key] == par[key], key
    [(kind, torques)] = py["spec"]["torques"].items()
    assert par["torque"] == (torques if kind == "range" else {"list": torques})
    assert py["raster_set"] == outputs["raster_set"]
    assert list(py["spec"]["polar_size"]) == outputs["polar_size"]
    # The rasters the CLI wrote are the ones Python returns.
    with open(tmp_path / "cart.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    assert rows and all(
        py["raster"][int(r["j"]), int(r["i"])] == (r["covered"] == "1") for r in rows
    )
    with open(tmp_path / "polar.csv", newline="") as f:
        covered = [r["covered"] == "1" for r in csv.DictReader(f)]
    assert covered == py["polar_raster"].ravel().tolist()

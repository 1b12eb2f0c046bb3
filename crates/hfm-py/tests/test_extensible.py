"""Extensible links from Python: Chain(axial_stiffness=..., axial_damping=...)
runs the CLI's `--axial-stiffness`/`--axial-damping` run exactly (simulate,
coverage, reach, export), the functions that take rigid links refuse them, and
bad values name the field."""

import json
import subprocess

import pytest

import hfm
from test_hfm import hfm_bin, read_csv

FLAGS = ["--axial-stiffness", "300,500,200", "--axial-damping", "0.05"]
KWARGS = dict(axial_stiffness=[300.0, 500.0, 200.0], axial_damping=0.05)


def test_simulate_equals_cli_csv_exactly(tmp_path):
    out = tmp_path / "ext.csv"
    subprocess.run([hfm_bin(), "simulate", *FLAGS, "--torque", "0.1", "--duration", "0.3",
                    "-o", str(out)], check=True, capture_output=True)
    header, rows = read_csv(out)
    res = hfm.simulate(hfm.Chain(**KWARGS), torque=0.1, duration=0.3)
    cols = [res[k] for k in ("t", "x", "y", "r", "phi")]
    for key in ("theta", "s", "omega", "sdot"):
        cols += [res[key][:, k] for k in range(3)]
    cols += [res["tau"], res["energy"]]
    assert len(header) == len(cols)
    for j, name in enumerate(header):
        bad = [(i, r[j], v) for i, (r, v) in enumerate(zip(rows, cols[j])) if float(r[j]) != v]
        assert not bad, f"{name}: first mismatch {bad[0]}"
    assert (res["s"][-1] > 0).all()


def test_coverage_equals_cli_workspace():
    args = ["--grid", "60", "--starts", "0", "--rtol", "1e-6", "--atol", "1e-6"]
    cli = json.loads(subprocess.run([hfm_bin(), "workspace", *FLAGS, *args, "--json"],
                                    check=True, capture_output=True, text=True).stdout)
    py = hfm.coverage(hfm.Chain(**KWARGS), start_sets_deg=[[0.0]], grid=60, rtol=1e-6,
                      atol=1e-6)
    assert py["disk_radius"] == cli["disk_radius"] > 0.18
    assert py["sets"][0]["coverage"] == cli["sets"][0]["coverage"]
    assert py["sets"][0]["rigid_disk_coverage"] == cli["sets"][0]["rigid_disk_coverage"]


def test_export_equals_cli_and_urdf_is_refused():
    cli = subprocess.run([hfm_bin(), "export", *FLAGS], check=True, capture_output=True,
                         text=True).stdout
    assert hfm.export(hfm.Chain(**KWARGS)) == cli
    with pytest.raises(ValueError, match="axial_stiffness"):
        hfm.export(hfm.Chain(**KWARGS), format="urdf")


def test_reach_past_the_rigid_reach_equals_cli():
    target = (-0.15, 0.12)
    cli = json.loads(subprocess.run(
        [hfm_bin(), "reach", *FLAGS, "--target", "-0.15,0.12", "--torque-range", "0,0.3",
         "--json"], check=True, capture_output=True, text=True).stdout)
    sols = hfm.reach(hfm.Chain(**KWARGS), target, torque_range=(0.0, 0.3))
    assert cli["reachable"] and sols
    assert [s["torque"] for s in sols] == [s["torque"] for s in cli["solutions"]]
    assert max(s["distance"] for s in sols) < 1e-8
    with pytest.raises(hfm.Unreachable, match="ideal workspace"):
        hfm.reach(hfm.Chain(), target, torque_range=(0.0, 0.3))


def test_rigid_only_functions_refuse_and_bad_values_are_named():
    chain = hfm.Chain(**KWARGS)
    assert chain.axial_stiffness == [300.0, 500.0, 200.0]
    assert hfm.Chain().axial_stiffness == []
    with pytest.raises(ValueError, match="axial_stiffness"):
        hfm.control(chain, target=(0.1, 0.0))
    with pytest.raises(ValueError, match="axial_stiffness"):
        hfm.montecarlo(chain, target=(0.1, 0.0), runs=2)
    with pytest.raises(ValueError, match=r"axial_stiffness\[1\] = -1"):
        hfm.Chain(axial_stiffness=[300.0, -1.0, 300.0])
    with pytest.raises(ValueError, match="axial_damping"):
        hfm.Chain(axial_damping=0.1)
    with pytest.raises(ValueError, match="among pegs"):
        hfm.Chain(axial_stiffness=300.0, obstacles=[(0.1, 0.0, 0.01)])

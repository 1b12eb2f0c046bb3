"""Pegs from Python: Chain(obstacles=...) runs the CLI's `--obstacle` run
exactly (the contact columns too), maps the same coverage, and the functions that do not take pegs
yet refuse a chain among pegs instead of ignoring them."""

import subprocess

import pytest

import hfm
from test_hfm import columns_of, hfm_bin, read_csv

PEGS = [(0.06, -0.06, 0.01), (-0.05, 0.1, 0.004)]


def test_simulate_among_pegs_equals_cli_csv_exactly(tmp_path):
    out = tmp_path / "pegs.csv"
    cli = ["--obstacle", "0.06,-0.06,0.01", "--obstacle", "-0.05,0.1,0.004",
           "--restitution", "0.5", "--friction", "0.3", "--stiction-speed", "2e-4",
           "--duration", "0.3"]
    subprocess.run([hfm_bin(), "simulate", *cli, "-o", str(out)], check=True,
                   capture_output=True)
    header, rows = read_csv(out)
    assert header[-2:] == ["contacts", "max_normal_force"]
    chain = hfm.Chain(obstacles=PEGS, restitution=0.5, friction=0.3, stiction_speed=2e-4)
    assert chain.obstacles == PEGS
    res = hfm.simulate(chain, duration=0.3)
    cols = columns_of(res, 3) + [res["contacts"], res["max_normal_force"]]
    assert len(header) == len(cols)
    assert len(rows) == len(res["t"])
    for j, name in enumerate(header):
        bad = [(i, r[j], v) for i, (r, v) in enumerate(zip(rows, cols[j])) if float(r[j]) != v]
        assert not bad, f"{name}: first mismatch {bad[0]}"
    assert max(res["contacts"]) >= 1
    assert res["contact_summary"]["events"] >= 1


def test_a_bad_peg_names_the_field():
    with pytest.raises(ValueError, match="friction = -0.1"):
        hfm.simulate(hfm.Chain(obstacles=PEGS, friction=-0.1))
    with pytest.raises(ValueError, match="obstacle.radius = -0.01"):
        hfm.Chain(obstacles=[(0.1, 0.0, -0.01)])
    with pytest.raises(ValueError, match="link 2 starts inside obstacle 1"):
        hfm.simulate(hfm.Chain(obstacles=[(0.0, -0.1, 0.01)]))


def test_functions_without_pegs_refuse_a_chain_among_pegs():
    chain = hfm.Chain(obstacles=PEGS)
    with pytest.raises(ValueError, match="does not take pegs yet"):
        hfm.paper(chain)


def test_control_among_a_peg_equals_the_cli():
    import json
    out = subprocess.run([hfm_bin(), "control", "--torque", "0.05", "--obstacle", "0.06,-0.06,0.01",
                          "--param-error", "0.05", "--noise", "0.02", "--json"], check=True,
                         capture_output=True, text=True)
    cli = json.loads(out.stdout)
    chain = hfm.Chain(obstacles=[(0.06, -0.06, 0.01)])
    py = hfm.control(chain, torque=0.05, param_error=0.05, noise=0.02)
    assert py["closed"] == cli["closed"]
    assert py["open"] == cli["open"]
    assert len(py["t"]) == cli["closed"]["ticks"]


def test_pivot_and_montecarlo_among_a_peg_equal_the_cli():
    import json
    flags = ["--target", "-0.07,0.1212", "--runs", "3", "--bracket-count", "10",
             "--rtol", "1e-6", "--atol", "1e-6", "--obstacle", "-0.012,0.09,0.005"]
    out = subprocess.run([hfm_bin(), "pivot", *flags, "--json"], check=True,
                         capture_output=True, text=True)
    cli = json.loads(out.stdout)["comparison"]
    chain = hfm.Chain(obstacles=[(-0.012, 0.09, 0.005)])
    py = hfm.pivot(chain, (-0.07, 0.1212), runs=3, grid=10, rtol=1e-6, atol=1e-6)
    assert py == cli
    assert py["pivot"]["ran"]["approach"]["pivot_onset"] is not None
    out = subprocess.run([hfm_bin(), "montecarlo", "--mode", "open", "--runs", "3",
                          "--target", "-0.07,0.1212", "--obstacle", "-0.012,0.09,0.005",
                          "--json"], check=True, capture_output=True, text=True)
    cli = json.loads(out.stdout)
    py = hfm.montecarlo(chain, target=(-0.07, 0.1212), runs=3, closed=False)
    assert py["approach"] == cli["approach"]
    assert py["summary"] == cli["spread"]


def test_reach_among_a_peg_equals_the_cli():
    import json
    flags = ["--target", "0,0.03", "--torque-range", "0.04,0.08", "--bracket-count", "6",
             "--obstacle", "-0.012,0.09,0.005"]
    out = subprocess.run([hfm_bin(), "reach", *flags, "--json"], check=True,
                         capture_output=True, text=True)
    cli = json.loads(out.stdout)
    chain = hfm.Chain(obstacles=[(-0.012, 0.09, 0.005)])
    py = hfm.reach(chain, (0.0, 0.03), torque_range=(0.04, 0.08), grid=6)
    assert [s["torque"] for s in py] == [s["torque"] for s in cli["solutions"]]
    assert [s["time"] for s in py] == [s["time"] for s in cli["solutions"]]
    assert [s["distance"] for s in py] == [s["radial_miss"] for s in cli["solutions"]]


def test_coverage_among_a_peg_equals_the_cli(tmp_path):
    import json
    flags = ["--starts", "0", "--torque-range", "0.1,0.3", "--grid", "60", "--rtol", "1e-6",
             "--atol", "1e-6", "--obstacle", "-0.012,0.09,0.005"]
    out = subprocess.run([hfm_bin(), "workspace", *flags, "--json"], check=True,
                         capture_output=True, text=True)
    cli = json.loads(out.stdout)
    chain = hfm.Chain(obstacles=[(-0.012, 0.09, 0.005)])
    py = hfm.coverage(chain, start_sets_deg=[[0.0]], torque_range=(0.1, 0.3), grid=60,
                      rtol=1e-6, atol=1e-6)
    assert py["method"] == cli["method"] == "continuous-range-among-pegs"
    for key in ("blocked_fraction", "discontinuities", "torques"):
        assert py[key] == cli[key], key
    for key in ("coverage", "free_coverage", "robust_coverage", "without_pegs"):
        assert py["sets"][0][key] == cli["sets"][0][key], key
    assert py["raster"].sum() > 0


@pytest.mark.parametrize(
    "cli_args, kwargs",
    [
        ([], {}),
        (["--links", "4", "--torque", "-0.1", "--theta0", "0.3"],
         dict(chain=dict(links=4), torque=-0.1, theta0=0.3)),
        (["--format", "urdf"], dict(format="urdf")),
        (["--obstacle", "0.06,-0.06,0.01", "--obstacle", "-0.05,0.1,0.004", "--link-radius", "0.002"],
         dict(chain=dict(obstacles=PEGS, link_radius=0.002))),
    ],
)
def test_export_equals_the_cli(tmp_path, cli_args, kwargs):
    out = tmp_path / "model.txt"
    subprocess.run([hfm_bin(), "export", *cli_args, "-o", str(out)], check=True,
                   capture_output=True)
    kwargs = dict(kwargs)
    chain = hfm.Chain(**kwargs.pop("chain", {}))
    assert hfm.export(chain, **kwargs) == out.read_text()
    with pytest.raises(ValueError, match="format"):
        hfm.export(chain, format="sdf")


def test_urdf_refuses_pegs():
    with pytest.raises(ValueError, match="URDF describes the robot only"):
        hfm.export(hfm.Chain(obstacles=PEGS), format="urdf")

"""hfm.plan() against the CLI's `hfm plan --json`: the same core call and
defaults, so the same plans, passage time and miss distance, number for number."""

import json
import subprocess

import hfm
import pytest
from test_hfm import hfm_bin

COARSE = dict(first_grid=4, switch_step=0.04, max_switch=0.12)
FLAGS = ["--first-grid", "4", "--switch-step", "0.04", "--max-switch", "0.12"]


def test_plan_parity_with_the_cli():
    out = subprocess.run([hfm_bin(), "plan", "--target", "0,0.03", *FLAGS, "--json"],
                         check=True, capture_output=True, text=True)
    cli = json.loads(out.stdout)
    py = hfm.plan(hfm.Chain(), (0.0, 0.03), **COARSE)
    for key in ["target", "reachable", "segments", "passage_time", "miss_distance", "plans",
                "unreachable", "nearest"]:
        assert py[key] == cli[key], key
    assert py["reachable"] and py["miss_distance"] < 1e-8
    assert len(py["segments"]) == 2


def test_plan_objective_parity_with_the_cli():
    out = subprocess.run([hfm_bin(), "plan", "--target", "0,0.03", *FLAGS, "--objective",
                          "speed", "--json"], check=True, capture_output=True, text=True)
    cli = json.loads(out.stdout)
    py = hfm.plan(hfm.Chain(), (0.0, 0.03), objective="speed", **COARSE)
    for key in ["objective", "segments", "passage_time", "miss_distance", "plans"]:
        assert py[key] == cli[key], key
    assert py["objective"] == "speed"
    assert py["plans"][0]["speed"] == min(p["speed"] for p in py["plans"])


def test_plan_monte_carlo_parity_with_the_cli():
    out = subprocess.run([hfm_bin(), "plan", "--target", "0,0.03", *FLAGS, "--runs", "8",
                          "--closed", "--seed", "3", "--json"],
                         check=True, capture_output=True, text=True)
    cli = json.loads(out.stdout)
    py = hfm.plan(hfm.Chain(), (0.0, 0.03), runs=8, closed=True, seed=3, **COARSE)
    assert py["monte_carlo"] == cli["monte_carlo"]
    assert py["monte_carlo"]["closed"] and len(py["monte_carlo"]["distances"]) == 8


def test_one_segment_plan_is_the_reach_torque():
    out = subprocess.run([hfm_bin(), "reach", "--target", "0.1,0", "--json"],
                         check=True, capture_output=True, text=True)
    reach = json.loads(out.stdout)
    py = hfm.plan(hfm.Chain(), (0.1, 0.0), segments=1)
    assert len(py["segments"]) == 1
    first = min(reach["solutions"], key=lambda s: s["time"])
    assert py["segments"][0]["torque"] == first["torque"]
    assert py["passage_time"] == first["time"]


def test_no_plan_names_the_nearest_passage():
    py = hfm.plan(hfm.Chain(), (0.0, 0.0), first_grid=2, switch_step=0.04, max_switch=0.04,
                  bracket_count=2, torque_range=(0.0, 0.02))
    assert not py["reachable"]
    assert "no 2-segment plan" in py["unreachable"]
    assert py["nearest"] is not None
    beyond = hfm.plan(hfm.Chain(), (0.3, 0.0), **COARSE)
    assert not beyond["reachable"]
    assert "outside the ideal workspace" in beyond["unreachable"]


MAP = dict(segments=2, start_sets_deg=[[0.0]], grid=60, first_grid=3, switch_step=0.04,
           max_switch=0.08)
MAP_FLAGS = ["--segments", "2", "--starts", "0", "--grid", "60", "--first-grid", "3",
             "--switch-step", "0.04", "--max-switch", "0.08"]


def test_plan_coverage_parity_with_the_cli():
    out = subprocess.run([hfm_bin(), "workspace", *MAP_FLAGS, "--json"],
                         check=True, capture_output=True, text=True)
    cli = json.loads(out.stdout)
    py = hfm.plan_coverage(hfm.Chain(), **MAP)
    for key in ["shape", "torque_range", "starts", "sets", "grid", "cell_size", "disk_radius",
                "switch_states", "paths", "truncated_paths", "discontinuities", "converged",
                "symmetry", "method_description", "raster_set"]:
        assert py[key] == cli[key], key
    s = py["sets"][0]
    assert s["coverage"] > s["single"] + 0.2
    assert py["raster"].shape == (60, 60)


def test_plan_coverage_of_one_segment_is_the_constant_torques():
    py = hfm.plan_coverage(hfm.Chain(), **{**MAP, "segments": 1,
                                          "first_grid": None, "switch_step": None,
                                          "max_switch": None})
    cov = hfm.coverage(hfm.Chain(), start_sets_deg=[[0.0]], grid=60)
    assert py["sets"][0]["coverage"] == cov["sets"][0]["coverage"]
    assert (py["raster"] == cov["raster"]).all()


def test_control_with_a_plan_parity_with_the_cli(tmp_path):
    plan = tmp_path / "p.toml"
    plan.write_text("[[segments]]\nstart = 0.0\nend = 0.08\ntorque = 0.1\n\n"
                    "[[segments]]\nstart = 0.08\nend = 0.2\ntorque = -0.2\n")
    args = ["--param-error", "0.05", "--noise", "0.02", "--seed", "3"]
    out = subprocess.run([hfm_bin(), "control", "--plan", str(plan), "--target", "0.05,0.1",
                          *args, "--json"], check=True, capture_output=True, text=True)
    cli = json.loads(out.stdout)
    py = hfm.control(hfm.Chain(), plan=str(plan), target=(0.05, 0.1), param_error=0.05,
                     noise=0.02, seed=3)
    for key in ["passage_time", "nominal_miss_distance", "closed", "open",
                "miss_ratio_open_closed"]:
        assert py[key] == cli[key], key
    assert py["plant_masses"] == cli["parameters"]["plant"]["masses"]
    assert len(py["t"]) == cli["closed"]["ticks"]
    with pytest.raises(ValueError, match="target"):
        hfm.control(hfm.Chain(), plan=str(plan))
    with pytest.raises(ValueError, match="torque"):
        hfm.control(hfm.Chain(), plan=str(plan), target=(0.05, 0.1), torque=0.1)


def test_plan_speed_bound_parity_with_the_cli():
    out = subprocess.run([hfm_bin(), "plan", "--target", "0,0.03", *FLAGS, "--max-speed", "3",
                          "--json"], check=True, capture_output=True, text=True)
    cli = json.loads(out.stdout)
    py = hfm.plan(hfm.Chain(), (0.0, 0.03), max_speed=3.0, **COARSE)
    for key in ["segments", "passage_time", "miss_distance", "plans", "unreachable"]:
        assert py[key] == cli[key], key
    assert all(p["speed"] <= 3.0 for p in py["plans"])


def test_plan_horizon_parity_with_the_cli():
    """The deepening horizon (default), --horizon and --all give the CLI's numbers."""
    for flags, kwargs in [([], {}), (["--horizon", "0.3"], {"horizon": 0.3}),
                          (["--all"], {"all": True})]:
        out = subprocess.run([hfm_bin(), "plan", "--target", "0,0.03", *FLAGS, *flags,
                              "--json"], check=True, capture_output=True, text=True)
        cli = json.loads(out.stdout)
        py = hfm.plan(hfm.Chain(), (0.0, 0.03), **COARSE, **kwargs)
        for key in ["horizon", "segments", "passage_time", "miss_distance", "plans"]:
            assert py[key] == cli[key], (flags, key)
    assert py["horizon"] is None
    with pytest.raises(ValueError, match="horizon"):
        hfm.plan(hfm.Chain(), (0.0, 0.03), horizon=-1.0, **COARSE)


def test_plan_gain_tuning_parity_with_the_cli():
    out = subprocess.run([hfm_bin(), "plan", "--target", "0,0.03", *FLAGS, "--objective", "peak",
                          "--runs", "8", "--closed", "--tune-gains", "--json"],
                         check=True, capture_output=True, text=True)
    cli = json.loads(out.stdout)
    py = hfm.plan(hfm.Chain(), (0.0, 0.03), objective="peak", runs=8, closed=True,
                  tune_gains=True, **COARSE)
    for key in ["gain_tuning", "monte_carlo", "segments"]:
        assert py[key] == cli[key], key
    assert py["gain_tuning"]["scale"] in py["gain_tuning"]["scales"]
    with pytest.raises(ValueError, match="tune_gains"):
        hfm.plan(hfm.Chain(), (0.0, 0.03), runs=4, tune_gains=True, **COARSE)


def test_plan_path_speed_bound_parity_with_the_cli():
    out = subprocess.run([hfm_bin(), "plan", "--target", "0,0.03", *FLAGS, "--max-path-speed",
                          "20", "--json"], check=True, capture_output=True, text=True)
    cli = json.loads(out.stdout)
    py = hfm.plan(hfm.Chain(), (0.0, 0.03), max_path_speed=20.0, **COARSE)
    for key in ["segments", "passage_time", "miss_distance", "plans", "horizon"]:
        assert py[key] == cli[key], key
    assert all(p["top_speed"] <= 20.0 for p in py["plans"])


def test_plan_continuation_parity_with_the_cli():
    out = subprocess.run([hfm_bin(), "plan", "--target", "0,0.03", *FLAGS, "--segments", "4",
                          "--grid-segments", "2", "--objective", "speed", "--json"],
                         check=True, capture_output=True, text=True)
    cli = json.loads(out.stdout)
    py = hfm.plan(hfm.Chain(), (0.0, 0.03), segments=4, grid_segments=2, objective="speed",
                  **COARSE)
    for key in ["segments", "passage_time", "miss_distance", "plans"]:
        assert py[key] == cli[key], key
    assert len(py["segments"]) == 4


def test_plan_ramp_parity_with_the_cli():
    out = subprocess.run([hfm_bin(), "plan", "--target", "0,0.03", *FLAGS, "--ramp", "0.02",
                          "--json"], check=True, capture_output=True, text=True)
    cli = json.loads(out.stdout)
    py = hfm.plan(hfm.Chain(), (0.0, 0.03), ramp=0.02, **COARSE)
    for key in ["segments", "passage_time", "miss_distance", "plans"]:
        assert py[key] == cli[key], key
    assert len(py["segments"]) == 6


def test_plan_random_firsts_parity_with_the_cli():
    out = subprocess.run([hfm_bin(), "plan", "--target", "0,0.03", *FLAGS, "--random-firsts",
                          "3", "--search-seed", "7", "--json"],
                         check=True, capture_output=True, text=True)
    cli = json.loads(out.stdout)
    py = hfm.plan(hfm.Chain(), (0.0, 0.03), random_firsts=3, search_seed=7, **COARSE)
    for key in ["segments", "passage_time", "miss_distance", "plans"]:
        assert py[key] == cli[key], key
    assert cli["parameters"]["random_firsts"] == 3

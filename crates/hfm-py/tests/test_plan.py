"""hfm.plan() against the CLI's `hfm plan --json`: the same core call and
defaults, so the same plans, passage time and miss distance, number for number."""

import json
import subprocess

import hfm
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


def test_no_plan_names_the_nearest_passage():
    py = hfm.plan(hfm.Chain(), (0.3, 0.0), **COARSE)
    assert not py["reachable"]
    assert "no two-segment plan" in py["unreachable"]
    assert py["nearest"] is not None

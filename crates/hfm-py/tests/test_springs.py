"""Joint springs from Python: Chain(stiffness=..., rest_angle=...) runs the
CLI's `--stiffness`/`--rest-angle` run exactly, and bad values name the field."""

import subprocess

import pytest

import hfm
from test_hfm import columns_of, hfm_bin, read_csv


def test_simulate_with_springs_equals_cli_csv_exactly(tmp_path):
    out = tmp_path / "springs.csv"
    subprocess.run([hfm_bin(), "simulate", "--stiffness", "0.005,0.01,0.02",
                    "--rest-angle", "0,0.3,-0.2", "--duration", "0.3", "-o", str(out)],
                   check=True, capture_output=True)
    header, rows = read_csv(out)
    chain = hfm.Chain(stiffness=[0.005, 0.01, 0.02], rest_angle=[0.0, 0.3, -0.2])
    res = hfm.simulate(chain, duration=0.3)
    cols = columns_of(res, 3)
    assert len(header) == len(cols)
    for j, name in enumerate(header):
        bad = [(i, r[j], v) for i, (r, v) in enumerate(zip(rows, cols[j])) if float(r[j]) != v]
        assert not bad, f"{name}: first mismatch {bad[0]}"
    free = hfm.simulate(hfm.Chain(), duration=0.3)
    assert free["x"][-1] != res["x"][-1]


def test_bad_springs_name_the_field():
    with pytest.raises(ValueError, match=r"stiffness\[0\] = -1"):
        hfm.Chain(stiffness=-1.0)
    with pytest.raises(ValueError, match="rest_angle: 2 values"):
        hfm.Chain(stiffness=0.01, rest_angle=[0.1, 0.2])

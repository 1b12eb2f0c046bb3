"""hfm.identify() against `hfm identify --json`: one spec (hfm-core's FitSpec),
the same recordings read by hfm-io, the same report types; every number equal.

Needs the workspace binary (HFM_BIN, or target/debug/hfm)."""

import json
import os
import subprocess
from pathlib import Path

import pytest

import hfm

ROOT = Path(__file__).resolve().parents[3]
RECS = [str(ROOT / "examples" / "recordings" / n) for n in ("rig_tau0.05.csv", "rig_tau0.08.csv")]
C3D = str(ROOT / "crates" / "hfm-io" / "testdata" / "tcp_int.c3d")


def cli_json(*args, ok=(0,)):
    binary = os.environ.get("HFM_BIN") or str(ROOT / "target" / "debug" / "hfm")
    if not os.access(binary, os.X_OK):
        pytest.skip("no hfm binary: set HFM_BIN or run `cargo build -p hfm-cli`")
    out = subprocess.run([binary, *args, "--json"], capture_output=True, text=True)
    assert out.returncode in ok, out.stderr
    return json.loads(out.stdout)


KEYS = ["estimates", "correlation", "fitted", "rms", "rms_per_recording", "rms_over_noise",
        "autocorrelation", "iterations", "converged", "failed", "warnings", "recordings"]


@pytest.mark.parametrize(
    "cli_args, kwargs",
    [
        ([], {}),
        (["--fit", "damping-per-joint", "--expected-noise", "1e-3", "--max-iterations", "20",
          "--fit-damping-rate"],
         dict(per_joint=True, expected_noise=1e-3, max_iterations=20, fit_damping_rate=True)),
        (["--fix-frame", "20,0.31,-0.12"], dict(fix_frame=(20.0, 0.31, -0.12))),
    ],
)
def test_identify_parity_with_the_cli(cli_args, kwargs):
    cli = cli_json("identify", *RECS, "--torque", "0.05,0.08", *cli_args)
    py = hfm.identify(hfm.Chain(), RECS, [0.05, 0.08], **kwargs)
    for key in KEYS:
        assert py[key] == cli[key], key
    assert py["damping"] == cli["fitted"]["damping"]


def test_identify_base_markers_parity_on_a_c3d():
    # The C3D's motion is analytic, not a chain's: the fit fails (exit 3) in
    # both front-ends alike, after reading the base plate in the rig's order.
    args = ["--base-markers", "BASE1,BASE3,BASE2", "--max-iterations", "1"]
    cli = cli_json("identify", C3D, "--torque", "0.05", *args, ok=(3,))
    py = hfm.identify(hfm.Chain(), [C3D], [0.05], max_iterations=1,
                      base_markers=("BASE1", "BASE3", "BASE2"))
    for key in KEYS:
        assert py[key] == cli[key], key
    assert py["failed"]
    with pytest.raises(ValueError, match="-y side"):
        hfm.identify(hfm.Chain(), [C3D], [0.05], base_markers=("BASE1", "BASE2", "BASE3"))

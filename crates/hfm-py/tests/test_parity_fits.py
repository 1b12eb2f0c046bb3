"""hfm.identify() and hfm.converge() against the CLI's --json: one spec each (FitSpec,
ConvergeSpec),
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
        "autocorrelation", "iterations", "converged", "failed", "warnings", "recordings",
        "confidence", "unidentified", "robust", "trace"]


@pytest.mark.parametrize(
    "cli_args, kwargs",
    [
        ([], {}),
        (["--fit", "damping-per-joint", "--expected-noise", "1e-3", "--max-iterations", "20",
          "--fit-damping-rate"],
         dict(per_joint=True, expected_noise=1e-3, max_iterations=20, fit_damping_rate=True)),
        (["--fix-frame", "20,0.31,-0.12"], dict(fix_frame=(20.0, 0.31, -0.12))),
        # The measurement model: bounds (the rotation in deg), Huber's loss,
        # profile intervals, a delay fitted with fixed onsets.
        (["--bounds", "damping=0,1.4e-4", "--bounds", "frame_rotation_deg=-90,19", "--loss",
          "huber", "--huber-threshold", "2", "--profile"],
         dict(bounds={"damping": (0.0, 1.4e-4), "frame_rotation_deg": (-90.0, 19.0)},
              loss="huber", huber_threshold=2.0, profile=True)),
        (["--fix-onset", "--fit-delay", "--delay", "0.02"],
         dict(fit_onset=False, fit_delay=True, delay=0.02)),
    ],
)
def test_identify_parity_with_the_cli(cli_args, kwargs):
    cli = cli_json("identify", *RECS, "--torque", "0.05,0.08", *cli_args)
    py = hfm.identify(hfm.Chain(), RECS, [0.05, 0.08], **kwargs)
    for key in KEYS:
        assert py[key] == cli[key], key
    assert py["damping"] == cli["fitted"]["damping"]


def test_validation_cross_validation_and_model_selection_parity_with_the_cli():
    cli = cli_json("identify", RECS[0], "--torque", "0.05", "--validate", RECS[1],
                   "--validate-torque", "0.08", "--select-links", "2,3")
    py = hfm.identify(hfm.Chain(), RECS[:1], [0.05], validate=RECS[1:], validate_torques=[0.08],
                      select_links=[2, 3])
    assert [(v["rms"], v["onset"]) for v in py["validation"]] == \
        [(v["rms"], v["onset"]) for v in cli["validation"]]
    assert py["model_selection"] == cli["model_selection"]
    assert py["cross_validation"] is None and cli["cross_validation"] is None
    cli = cli_json("identify", RECS[0], "--torque", "0.05", "--select-links", "3,4",
                   "--split", "rope")
    py = hfm.identify(hfm.Chain(), RECS[:1], [0.05], select_links=[3, 4], split="rope")
    assert py["model_selection"] == cli["model_selection"]
    assert cli["model_selection"]["split"] == "rope"
    cli = cli_json("identify", *RECS, "--torque", "0.05,0.08", "--cross-validate")
    py = hfm.identify(hfm.Chain(), RECS, [0.05, 0.08], cross_validate=True)
    assert [(f["held_out"]["rms"], f["fit_rms"], f["estimates"]) for f in py["cross_validation"]] == \
        [(f["rms_held_out"], f["fit_rms"], f["estimates"]) for f in cli["cross_validation"]]
    with pytest.raises(ValueError, match="loss"):
        hfm.identify(hfm.Chain(), RECS[:1], [0.05], loss="cauchy")
    with pytest.raises(ValueError, match="dampin"):
        hfm.identify(hfm.Chain(), RECS[:1], [0.05], bounds={"dampin": (0.0, 1.0)})
    with pytest.raises(ValueError, match="validate_torques"):
        hfm.identify(hfm.Chain(), RECS[:1], [0.05], validate=RECS[1:])
    with pytest.raises(ValueError, match="two recordings"):
        hfm.identify(hfm.Chain(), RECS[:1], [0.05], cross_validate=True)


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


# hfm.converge() against `hfm converge --json`: one ConvergeSpec, one call.
@pytest.mark.parametrize(
    "cli_args, kwargs",
    [
        ([], {}),
        (["--splits", "10,3,3,20", "--torque", "0.08", "--duration", "0.1", "--rope-length",
          "0.2", "--bending-damping", "2e-5", "--rtol", "1e-8", "--atol", "1e-8"],
         dict(splits=[10, 3, 3, 20], torque=0.08, duration=0.1, length=0.2,
              bending_damping=2e-5, tol=1e-8)),
    ],
)
def test_converge_parity_with_the_cli(cli_args, kwargs):
    cli = cli_json("converge", *cli_args)
    py = hfm.converge(**kwargs)
    assert py["rows"] == cli["rows"]
    assert py["splits"] == cli["parameters"]["splits"]
    assert py["finest"] == cli["parameters"]["finest"]
    assert py["three_link_fit"] is None and cli["three_link_fit"] is None


def test_converge_bad_input_names_the_field():
    for kwargs, field in [(dict(splits=[5]), "splits"), (dict(length=-1.0), "rope_length"),
                          (dict(fit_three_links=True, noise=-1.0), "noise")]:
        with pytest.raises(ValueError, match=field):
            hfm.converge(**kwargs)


def test_identify_stiffness_parity_with_the_cli():
    args = ["--stiffness", "0.002", "--fit-stiffness", "--max-iterations", "10"]
    cli = cli_json("identify", *RECS, "--torque", "0.05,0.08", *args)
    py = hfm.identify(hfm.Chain(stiffness=0.002), RECS, [0.05, 0.08], fit_stiffness=True,
                      max_iterations=10)
    for key in KEYS:
        assert py[key] == cli[key], key
    names = [e["name"] for e in py["estimates"]]
    assert "stiffness" in names, names


def write_rig_record(path, delay=0.008, latency=0.003):
    """A rig record of the paper's rig under 0.05 N m: source clock 5 s ahead,
    frames at 1 kHz reaching the host `latency` s late, commands every 4 ms
    from host 0.015 s acting `delay` s later (the torque acts at 20 ms from
    the first frame)."""
    sim = hfm.simulate(hfm.Chain(), torque=0.05, duration=0.5, sample_interval=1e-3)
    t, x, y = list(sim["t"]), list(sim["x"]), list(sim["y"])
    acts = 0.020
    rest = (x[0], y[0])
    rows = ["kind,t_host,t_source,frame,x,y,tau"]
    for k in range(520):
        s = k * 1e-3
        j = round((s - acts) * 1e3)
        px, py = rest if j <= 0 else (x[j], y[j])
        rows.append(f"frame,{s + latency:.7f},{5.0 + s:.7f},{k},{px:.7f},{py:.7f},")
    h0 = h = 0.015
    while h < 0.52:
        rows.append(f"command,{h:.7f},,,,,0.05")
        h += 0.004
    Path(path).write_text("\n".join(rows) + "\n")
    # Host 0.015 s is 0.015 - latency on the mocap clock (the offset is taken
    # from the frames' latency); the torque acts at 0.020: the delay between.
    return acts - (h0 - latency)


def test_a_rig_record_is_fitted_with_its_delay_by_both_front_ends(tmp_path):
    rec = tmp_path / "record.csv"
    expected = write_rig_record(rec)
    cli = cli_json("identify", str(rec), "--fit-delay", "--fix-frame", "0,0,0")
    py = hfm.identify(hfm.Chain(), [str(rec)], fit_delay=True, fix_frame=(0.0, 0.0, 0.0))
    for key in KEYS:
        assert py[key] == cli[key], key
    delay = next(e for e in py["estimates"] if e["name"] == "delay")
    assert abs(delay["value"] - expected) < 2e-5, delay
    damping = next(e for e in py["estimates"] if e["name"] == "damping")
    assert abs(damping["value"] / 1.5e-4 - 1) < 1e-3, damping
    assert py["recordings"][0]["format"] == "rig-record"
    with pytest.raises(ValueError, match="rig record"):
        hfm.identify(hfm.Chain(), [str(rec)], [0.05])
    with pytest.raises(ValueError, match="not a rig record"):
        hfm.identify(hfm.Chain(), RECS[:1])

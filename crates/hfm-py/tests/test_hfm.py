"""Tests of the hfm Python bindings.

The CLI comparisons need the workspace binary: set HFM_BIN, or build it with
`cargo build -p hfm-cli` in the workspace root (target/debug/hfm or
target/release/hfm is used); they are skipped when none is found.
"""

import csv
import json
import os
import subprocess
import threading
import time
from pathlib import Path

import numpy as np
import pytest

import hfm

HERE = Path(__file__).resolve().parent
ROOT = HERE.parents[2]  # the workspace root (crates/hfm-py/tests -> ../../..)
REFERENCE = HERE / "../../../../shared/reference/n3_default_tau005.csv"


def hfm_bin():
    candidates = [os.environ.get("HFM_BIN")] + [
        str(ROOT / "target" / p / "hfm") for p in ("debug", "release")
    ]
    for c in candidates:
        if c and os.path.isfile(c) and os.access(c, os.X_OK):
            return c
    pytest.skip("no hfm binary: set HFM_BIN or run `cargo build -p hfm-cli`")


def read_csv(path):
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    return rows[0], rows[1:]


def columns_of(result, links):
    """The CSV's columns, in its order, from a simulate() result."""
    cols = [result[k] for k in ("t", "x", "y", "r", "phi")]
    cols += [result["theta"][:, k] for k in range(links)]
    cols += [result["omega"][:, k] for k in range(links)]
    cols += [result["tau"], result["energy"]]
    return cols


@pytest.mark.parametrize(
    "cli_args, kwargs, links",
    [
        ([], {}, 3),
        (
            ["--links", "4", "--length", "0.05,0.06,0.07,0.08", "--mass", "0.01",
             "--damping", "2e-4", "--mass-at", "0.6", "--rod-inertia", "--torque", "-0.12",
             "--duration", "0.3", "--theta0", "0.3", "--omega0", "-1,0,1,0.5",
             "--sample-interval", "0.0007", "--rtol", "1e-9", "--atol", "1e-11"],
            dict(chain=dict(links=4, length=[0.05, 0.06, 0.07, 0.08], mass=0.01,
                            damping=2e-4, mass_at=0.6, rod_inertia=True),
                 torque=-0.12, duration=0.3, theta0=0.3, omega0=[-1, 0, 1, 0.5],
                 sample_interval=0.0007, rtol=1e-9, atol=1e-11),
            4,
        ),
        (["--links", "2", "--method", "rk4", "--torque", "0.2", "--duration", "0.05"],
         dict(chain=dict(links=2), method="rk4", torque=0.2, duration=0.05), 2),
        (["--links", "10", "--length", "0.018", "--mass", "0.0039", "--damping", "2e-4",
          "--method", "esdirk5", "--torque", "0.05", "--duration", "0.05"],
         dict(chain=dict(links=10, length=0.018, mass=0.0039, damping=2e-4),
              method="esdirk5", torque=0.05, duration=0.05), 10),
    ],
)
def test_simulate_equals_cli_csv_exactly(tmp_path, cli_args, kwargs, links):
    out = tmp_path / "run.csv"
    subprocess.run([hfm_bin(), "simulate", *cli_args, "-o", str(out)], check=True,
                   capture_output=True)
    header, rows = read_csv(out)
    kwargs = dict(kwargs)
    chain = hfm.Chain(**kwargs.pop("chain", {}))
    res = hfm.simulate(chain, **kwargs)
    cols = columns_of(res, links)
    assert len(header) == len(cols)
    assert len(rows) == len(res["t"])
    for j, name in enumerate(header):
        text = [row[j] for row in rows]
        values = cols[j]
        bad = [(i, s, v) for i, (s, v) in enumerate(zip(text, values)) if float(s) != v]
        assert not bad, f"{name}: first mismatch {bad[0]}"


def test_reference_trajectory():
    if not REFERENCE.is_file():
        pytest.skip(f"{REFERENCE} absent")
    data = np.loadtxt(REFERENCE, delimiter=",", skiprows=1)
    res = hfm.simulate(hfm.Chain())
    assert res["theta"].shape == (len(data), 3)
    np.testing.assert_allclose(res["t"], data[:, 0], rtol=0, atol=1e-15)
    err_xy = np.max(np.hypot(res["x"] - data[:, 1], res["y"] - data[:, 2]))
    err_th = np.max(np.abs(res["theta"] - data[:, 3:6]))
    print(f"\nreference: max TCP error {err_xy:.3e} m, max angle error {err_th:.3e} rad")
    assert err_xy < 1e-9
    assert err_th < 1e-8


def test_chain_properties():
    c = hfm.Chain(links=2, length=[0.1, 0.2], mass=0.5, rod_inertia=True)
    assert c.links == 2
    assert c.length == [0.1, 0.2]
    assert c.mass == [0.5, 0.5]
    assert c.damping == [1.5e-4, 1.5e-4]
    assert c.mass_at == 0.5 and c.rod_inertia
    assert c.reach == pytest.approx(0.3)
    assert c.total_mass == pytest.approx(1.0)
    assert c.inertia == pytest.approx([0.5 * 0.01 / 12, 0.5 * 0.04 / 12])
    assert "links=2" in repr(c)
    d = hfm.Chain()
    assert (d.links, d.length, d.mass, d.damping) == (3, [0.06] * 3, [0.013] * 3, [1.5e-4] * 3)


@pytest.mark.parametrize(
    "make, field",
    [
        (lambda: hfm.Chain(links=0), "N = 0"),
        (lambda: hfm.Chain(length=-0.06), "length"),
        (lambda: hfm.Chain(mass=[0.1, 0.2]), "mass"),
        (lambda: hfm.Chain(damping=-1.0), "damping"),
        (lambda: hfm.Chain(mass_at=1.5), "mass_at"),
        (lambda: hfm.simulate(hfm.Chain(), duration=-1.0), "duration"),
        (lambda: hfm.simulate(hfm.Chain(), sample_interval=0.0), "sample_interval"),
        (lambda: hfm.simulate(hfm.Chain(), rtol=-1.0), "rtol"),
        (lambda: hfm.simulate(hfm.Chain(), theta0=[0.0, 1.0]), "theta0"),
        (lambda: hfm.simulate(hfm.Chain(), method="euler"), "method"),
        (lambda: hfm.first_cycle(hfm.Chain(), 0.0), "torque"),
        (lambda: hfm.sweep(hfm.Chain(), [0.1], starts_deg=[float("nan")]), "starts_deg"),
        (lambda: hfm.reach(hfm.Chain(), (0.1, 0.0), torque_range=(0.3, -0.3)), "torque_range"),
        (lambda: hfm.coverage(hfm.Chain(), grid=2), "grid"),
    ],
)
def test_bad_input_raises_value_error_naming_the_field(make, field):
    with pytest.raises(ValueError, match=field):
        make()


def test_first_cycle_and_sweep_agree():
    chain = hfm.Chain()
    fc = hfm.first_cycle(chain, 0.05)
    assert fc["completed"]
    assert fc["t"][-1] == fc["cycle_time"]
    assert abs(fc["phi"][-1]) == pytest.approx(2 * np.pi, abs=1e-9)
    [m] = hfm.sweep(chain, [0.05])["paths"]
    assert m["cycle_time"] == fc["cycle_time"]
    np.testing.assert_array_equal(m["x"], fc["x"])
    assert m["start"] == 0.0 and m["min_radius"]["r"] < chain.reach


def test_sweep_equals_cli_json(tmp_path):
    torques = [-0.2, -0.05, 0.02, 0.1, 0.3]
    out = subprocess.run(
        [hfm_bin(), "sweep", "--json", "--torques", ",".join(map(str, torques)),
         "--starts", "0,45"],
        check=True, capture_output=True, text=True,
    ).stdout
    cli = json.loads(out)["paths"]
    py = hfm.sweep(hfm.Chain(), torques, starts_deg=[0, 45])["paths"]
    assert len(py) == len(cli) == 10
    for p, c in zip(py, cli):
        assert (p["torque"], p["start"]) == (c["torque"], c["start"])
        assert p["cycle_time"] == c["cycle_time"]
        assert p["min_radius"]["r"] == c["min_radius"]["r"]
        assert len(p["t"]) == c["samples"]


def test_sweep_1000_timing_vs_cli():
    """A measurement, printed (run with -s), not an assertion on wall time."""
    chain = hfm.Chain()
    release = ROOT / "target" / "release" / "hfm"
    exe = str(release) if release.is_file() else None
    if exe is None:
        try:
            exe = hfm_bin()
        except pytest.skip.Exception:
            exe = None
    torques = list(np.linspace(0.01, 0.3, 1000))
    line = ""
    if exe:
        t0 = time.perf_counter()
        out = subprocess.run(
            [exe, "sweep", "--json", "--torque-range", "0.01,0.3", "--count", "1000"],
            check=True, capture_output=True, text=True,
        ).stdout
        t_cli = time.perf_counter() - t0
        cli = json.loads(out)
        torques = cli["parameters"]["torques"]  # the CLI's exact torques
        line = (f", CLI `hfm sweep --torque-range 0.01,0.3 --count 1000` {t_cli:.2f} s wall "
                f"({cli['wall_time']:.2f} s tracing; {Path(exe).parent.name} binary)")
    t0 = time.perf_counter()
    members = hfm.sweep(chain, torques)["paths"]
    t_py = time.perf_counter() - t0
    assert len(members) == 1000 and all(m["completed"] for m in members)
    if exe:
        same = sum(p["cycle_time"] == c["cycle_time"] for p, c in zip(members, cli["paths"]))
        line += f"; identical cycle times {same}/1000"
        assert same == 1000
    print(f"\nsweep of 1000 torques: python hfm.sweep {t_py:.2f} s" + line)


def test_sweep_from_two_threads():
    chain = hfm.Chain()
    torques = list(np.linspace(0.05, 0.3, 40))
    expected = [m["cycle_time"] for m in hfm.sweep(chain, torques)["paths"]]
    results, errors = {}, []
    ticks = [0]
    done = threading.Event()

    def work(k):
        try:
            results[k] = [m["cycle_time"] for m in hfm.sweep(chain, torques)["paths"]]
        except Exception as e:  # noqa: BLE001
            errors.append(e)

    def ticker():
        # Runs Python code only while the sweeps have released the GIL.
        while not done.is_set():
            ticks[0] += 1
            time.sleep(0.001)

    tk = threading.Thread(target=ticker)
    tk.start()
    threads = [threading.Thread(target=work, args=(k,)) for k in range(2)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    done.set()
    tk.join()
    assert not errors
    assert results[0] == expected and results[1] == expected
    assert ticks[0] > 5


def test_coverage():
    chain = hfm.Chain()
    cov = hfm.coverage(chain, start_sets_deg=[[0.0, 90.0]], grid=100)
    [s] = cov["sets"]
    assert 0.0 < s["coverage"] <= 1.0
    per_start = [p["coverage"] for p in s["per_start"]]
    assert len(per_start) == 2
    assert cov["torques_evaluated"] == len(cov["torques"]) > 0
    assert cov["raster"].shape == (100, 100)
    assert cov["raster"].mean() <= s["coverage"]  # the disk is part of the square
    # Rotated starts cover the same fraction (up to the raster).
    assert per_start[0] == pytest.approx(per_start[1], abs=0.02)


def test_reach_hits_the_target_and_unreachable_raises():
    chain = hfm.Chain()
    fc = hfm.first_cycle(chain, 0.08)
    k = len(fc["x"]) // 3
    target = (fc["x"][k], fc["y"][k])
    sols = hfm.reach(chain, target)
    assert sols
    assert any(abs(s["torque"] - 0.08) < 1e-5 for s in sols), sols
    with pytest.raises(hfm.Unreachable, match="outside the ideal workspace") as e:
        hfm.reach(chain, (0.5, 0.0))
    assert e.value.nearest["distance"] == pytest.approx(0.5 - chain.reach)
    assert issubclass(hfm.Unreachable, Exception)


def test_control_without_error_makes_no_correction():
    out = hfm.control(hfm.Chain(), torque=0.05)
    tau = np.asarray(out["tau"])
    assert np.all(np.abs(tau - 0.05) < 1e-6 * 0.05)
    assert out["closed"]["completed"] and out["open"]["completed"]


def test_control_switches_paths_better_than_open_loop():
    out = hfm.control(hfm.Chain(), torque=0.04, desired_torque=0.06)
    assert abs(out["closed"]["error_at_watch"]) < abs(out["open"]["error_at_watch"])


def test_montecarlo_spread_vanishes_without_noise_and_is_seeded():
    chain = hfm.Chain()
    quiet = hfm.montecarlo(chain, runs=4, param_error=0.0, noise=0.0)
    assert quiet["max_spread"] < 1e-12
    a = hfm.montecarlo(chain, runs=8, seed=3)
    b = hfm.montecarlo(chain, runs=8, seed=3)
    assert a["max_spread"] == b["max_spread"] and a["max_spread"] > 1e-4


def cli_json(*args):
    out = subprocess.run([hfm_bin(), *args, "--json"], check=True, capture_output=True, text=True)
    return json.loads(out.stdout)


# The CLI and Python run one library call (hfm-core's control::results) on one
# spec with one set of defaults: every reported number agrees exactly.
@pytest.mark.parametrize(
    "cli_args, kwargs",
    [
        ([], {}),
        (["--torque", "0.04", "--desired-torque", "0.06", "--param-error", "0.05",
          "--noise", "0.02", "--seed", "3", "--kp", "2", "--ki", "0.1", "--rate", "200"],
         dict(torque=0.04, desired_torque=0.06, param_error=0.05, noise=0.02, seed=3,
              kp=2.0, ki=0.1, rate=200.0)),
        (["--target=0.1,-0.05", "--param-error", "0.03", "--seed", "1"],
         dict(target=(0.1, -0.05), param_error=0.03, seed=1)),
    ],
)
def test_control_parity_with_the_cli(cli_args, kwargs):
    cli = cli_json("control", *cli_args)
    py = hfm.control(hfm.Chain(), **kwargs)
    assert py["closed"] == cli["closed"]
    assert py["open"] == cli["open"]
    assert py["error_ratio_open_closed"] == cli["error_ratio_open_closed"]
    assert py["feed_forward_torque"] == cli["parameters"]["feed_forward"]["torque"]
    assert py["desired_torque"] == cli["parameters"]["desired_torque"]
    assert py["watch_deg"] == cli["parameters"]["watch"]["angle_deg"]
    assert len(py["t"]) == cli["closed"]["ticks"]


@pytest.mark.parametrize(
    "cli_args, kwargs",
    [
        (["--runs", "6"], dict(runs=6)),
        (["--runs", "5", "--mode", "open", "--torque", "-0.07", "--seed", "9",
          "--param-error", "0.1", "--noise", "0.01", "--phi-step-deg", "2"],
         dict(runs=5, closed=False, torque=-0.07, seed=9, param_error=0.1, noise=0.01,
              phi_step_deg=2.0)),
        (["--runs", "4", "--target=0.12,0.03"], dict(runs=4, target=(0.12, 0.03))),
    ],
)
def test_montecarlo_parity_with_the_cli(cli_args, kwargs):
    cli = cli_json("montecarlo", *cli_args)
    py = hfm.montecarlo(hfm.Chain(), **kwargs)
    assert py["summary"] == cli["spread"]
    assert py["convergence_angle_deg"] == cli["convergence_angle_deg"]
    assert py["miss_distance"] == cli["miss_distance"]
    assert py["feed_forward_torque"] == cli["parameters"]["feed_forward"]["torque"]


def test_control_and_montecarlo_defaults_are_the_clis():
    # Closed loop by default, as `hfm montecarlo`; the paper's uncertainty.
    py = hfm.montecarlo(hfm.Chain(), runs=3)
    assert py["convergence_angle_deg"] is not None
    with pytest.raises(ValueError, match="torque"):
        hfm.control(hfm.Chain(), torque=0.05, target=(0.1, 0.0))
    with pytest.raises(hfm.Unreachable, match="outside the ideal workspace"):
        hfm.control(hfm.Chain(), target=(0.5, 0.0))
    with pytest.raises(ValueError, match="kp"):
        hfm.control(hfm.Chain(), kp=-1.0)


def test_paper_parity_with_the_cli(tmp_path):
    # The study layer's reproduce(), from the CLI (which then draws) and from Python.
    sizes = ["--runs", "4", "--seeds", "2", "--grid", "64"]
    cli = cli_json("paper", "--out", str(tmp_path / "paper"), *sizes)
    py = hfm.paper(runs=4, seeds=2, grid=64)
    assert py["claims"] == cli["claims"]
    for key, value in py["parameters"].items():
        assert cli["parameters"][key] == value, key
    assert py["warnings"] == cli["warnings"]
    with pytest.raises(ValueError, match="runs"):
        hfm.paper(runs=1)


@pytest.mark.parametrize(
    "cli_args, start_deg",
    [
        (["--target=0.05,-0.1"], 0.0),
        (["--target=-0.1,-0.05", "--prefer", "least-torque"], 0.0),
        (["--target=0.0,0.15", "--starts", "180"], 180.0),
    ],
)
def test_reach_and_verify_parity_with_the_cli(cli_args, start_deg):
    cli = cli_json("reach", *cli_args, "--verify")
    chain = hfm.Chain()
    sols = hfm.reach(chain, tuple(map(float, cli_args[0].split("=")[1].split(","))),
                     starts_deg=[start_deg])
    assert [s["torque"] for s in sols] == [s["torque"] for s in cli["solutions"]]
    v = hfm.verify(chain, (cli["target"]["x"], cli["target"]["y"]), cli["chosen"]["torque"],
                   start_deg=start_deg)
    assert v == cli["verify"]
    assert v["ok"] and v["miss"] < 1e-6


def test_a_scenario_file_gives_the_clis_run(tmp_path):
    f = tmp_path / "s.toml"
    f.write_text("[chain]\nlinks = 4\nlength = [0.05, 0.06, 0.07, 0.08]\nmass = 0.01\n"
                 "damping = 2e-4\n[start]\ntheta0 = 0.3\n[solver]\nrtol = 1e-10\n"
                 "atol = 1e-10\n[input]\ntorque = -0.08\n")
    out = tmp_path / "run.csv"
    subprocess.run([hfm_bin(), "simulate", "--scenario", str(f), "--duration", "0.2", "-o", str(out)],
                   check=True, capture_output=True)
    header, rows = read_csv(out)
    s = hfm.load_scenario(f)
    assert s["chain"].links == 4 and s["chain"].length == [0.05, 0.06, 0.07, 0.08]
    assert s["theta0"] == [0.3] * 4 and s["torque"] == -0.08 and s["rtol"] == 1e-10
    res = hfm.simulate(s["chain"], torque=s["torque"], duration=0.2, theta0=s["theta0"],
                       omega0=s["omega0"], rtol=s["rtol"], atol=s["atol"], method=s["method"])
    cols = columns_of(res, 4)
    assert [float(v) for v in rows[-1]] == [float(c[-1]) for c in cols]
    with pytest.raises(ValueError, match="at least one link"):
        bad = tmp_path / "bad.toml"
        bad.write_text("[chain]\nlinks = 0\n")
        hfm.load_scenario(bad)


def test_recordings_read_as_the_cli_reads_them():
    recs = [ROOT / "examples" / "recordings" / n for n in ("rig_tau0.05.csv", "rig_tau0.08.csv")]
    cli = cli_json("identify", *map(str, recs), "--torque", "0.05,0.08")
    data = [hfm.read_recording(r) for r in recs]
    for d, j in zip(data, cli["recordings"]):
        assert len(d["t"]) == j["frames"] and d["t"][0] == j["t_first"]
        assert int(np.isnan(d["x"]).sum()) == j["missing"]
    with pytest.raises(ValueError, match="units"):
        hfm.read_recording(recs[0], units="inch")
    with pytest.raises(ValueError, match="missing.csv"):
        hfm.read_recording(ROOT / "missing.csv")


def test_converge_parity_with_the_cli():
    cli = cli_json("converge", "--splits", "3,10,30", "--fit-three-links", "--per-joint")
    py = hfm.converge(splits=[3, 10, 30], fit_three_links=True, per_joint=True)
    assert len(py["rows"]) == len(cli["rows"])
    for p, c in zip(py["rows"], cli["rows"]):
        for key, value in p.items():
            assert c[key] == value, key
    assert py["three_link_fit"] == cli["three_link_fit"]


def test_identify_recovers_the_damping_of_a_rotated_recording():
    chain = hfm.Chain()
    rng = np.random.default_rng(5)
    recs = []
    for tau in (0.03, 0.07):
        run = hfm.simulate(chain, torque=tau, duration=0.6, sample_interval=1e-3)
        psi = np.deg2rad(20.0)
        x = np.cos(psi) * run["x"] - np.sin(psi) * run["y"] + 0.3 + 5e-4 * rng.standard_normal(run["x"].size)
        y = np.sin(psi) * run["x"] + np.cos(psi) * run["y"] - 0.1 + 5e-4 * rng.standard_normal(run["x"].size)
        recs.append((list(run["t"]), list(x), list(y)))
    guess = hfm.Chain(damping=2.1e-4)
    fit = hfm.identify(guess, recs, [0.03, 0.07])
    b = next(e for e in fit["estimates"] if e["name"] == "damping")
    assert abs(b["value"] - 1.5e-4) < 0.02 * 1.5e-4, b
    rot = next(e for e in fit["estimates"] if e["name"] == "frame_rotation_deg")
    assert rot["unit"] == "deg" and abs(rot["value"] - 20.0) < 0.5
    with pytest.raises(ValueError, match="torques"):
        hfm.identify(guess, recs, [0.03, 0.05, 0.07])

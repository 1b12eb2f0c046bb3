"""hfm against MuJoCo on hfm's job, in one process, one thread (not run by CI).

Needs the Python bindings (`maturin develop --release` in crates/hfm-py) and the
PyPI `mujoco` package, in one venv:

    python3 -m venv .venv-bench
    .venv-bench/bin/pip install mujoco numpy maturin
    (cd crates/hfm-py && VIRTUAL_ENV=$PWD/../../.venv-bench ../../.venv-bench/bin/maturin develop --release)
    cargo build --release -p hfm-cli
    .venv-bench/bin/python scripts/bench_vs_mujoco.py target/release/hfm [--rope-1000]

MuJoCo runs the model `hfm export --format mjcf` writes (checked against hfm
by scripts/check_export.py); its steps run in C (`mj_step(..., nstep=k)`
between samples every 0.01 s), one thread. Errors are the largest TCP
distance, every 0.01 s, from an accurate hfm run (rtol 1e-12; hfm's
tolerance sweep checks those against the dense oracle, tests/tolerance.rs).

1. The paper's rig, 20 torques 0.01..0.3 N m (geometric), 1 s each: MuJoCo RK4
   at dt = 1e-4 s against hfm at the tolerance that errs no more.
2. Ropes (0.18 m, 0.039 kg, b = 2e-4, 0.05 N m, 0.3 s from rest), N = 30, 100
   (and 1000 with --rope-1000): hfm at TCP error <= 1e-5 m; MuJoCo
   implicitfast at dt = 1e-5 s (MuJoCo's XML reader refuses the 1000 nested
   bodies of N = 1000: the script says so).
3. One first cycle of the rig at 0.05 N m at hfm's default tolerance.
"""
import os
import subprocess
import sys
import tempfile
import time

import hfm
import mujoco
import numpy as np

HFM = sys.argv[1]
SAMPLE = 0.01


def best_of(f, repeat=5):
    """Smallest wall time of `repeat` calls of f, s, and f's last result."""
    best, out = float("inf"), None
    for _ in range(repeat):
        t0 = time.perf_counter()
        out = f()
        best = min(best, time.perf_counter() - t0)
    return best, out


def chain_flags(links, length, mass, damping):
    return ["--links", str(links), "--length", repr(length), "--mass", repr(mass),
            "--damping", repr(damping)]


def mujoco_model(flags, torque, integrator, dt):
    with tempfile.TemporaryDirectory() as tmp:
        xml = os.path.join(tmp, "m.xml")
        subprocess.run([HFM, "export", "--format", "mjcf", "-o", xml, *flags,
                        "--torque", repr(float(torque))], check=True, stderr=subprocess.DEVNULL)
        model = mujoco.MjModel.from_xml_path(xml)
    model.opt.timestep = dt
    model.opt.integrator = integrator
    return model


def mujoco_path(model, duration):
    """TCP every SAMPLE s; the steps between samples run in C."""
    data = mujoco.MjData(model)
    mujoco.mj_resetDataKeyframe(model, data, 0)
    site = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_SITE, "tcp")
    per = int(round(SAMPLE / model.opt.timestep))
    out = []
    for k in range(int(round(duration / SAMPLE)) + 1):
        if k > 0:
            mujoco.mj_step(model, data, nstep=per)
        mujoco.mj_kinematics(model, data)
        out.append(data.site_xpos[site][:2].copy())
    return np.array(out)


def hfm_path(chain, torque, duration, tol, method="auto"):
    r = hfm.simulate(chain, torque=torque, duration=duration, sample_interval=SAMPLE,
                     rtol=tol, atol=tol, method=method)
    return np.stack([r["x"], r["y"]], axis=1)


def err(a, b):
    return float(np.max(np.hypot(a[:, 0] - b[:, 0], a[:, 1] - b[:, 1])))


def rig():
    print("== the paper's rig, 20 torques 0.01..0.3 N m, 1 s each")
    chain = hfm.Chain()
    flags = chain_flags(3, 0.06, 0.013, 1.5e-4)
    torques = [float(t) for t in np.geomspace(0.01, 0.3, 20)]
    refs = [hfm_path(chain, t, 1.0, 1e-12, "dop853") for t in torques]
    models = [mujoco_model(flags, t, mujoco.mjtIntegrator.mjINT_RK4, 1e-4) for t in torques]
    t_mj, paths = best_of(lambda: [mujoco_path(m, 1.0) for m in models], 3)
    e_mj = max(err(p, r) for p, r in zip(paths, refs))
    print(f"MuJoCo RK4 dt 1e-4: {t_mj * 1e3:.1f} ms, max TCP error {e_mj:.2e} m")
    for tol in [1e-5, 5e-6, 2e-6, 1e-6, 1e-7, 1e-8, 1e-9]:
        t_h, paths = best_of(lambda: [hfm_path(chain, t, 1.0, tol) for t in torques])
        e_h = max(err(p, r) for p, r in zip(paths, refs))
        mark = "  <- errs no more than MuJoCo" if e_h <= e_mj else ""
        print(f"hfm auto rtol {tol:.0e}: {t_h * 1e3:.2f} ms, max TCP error {e_h:.2e} m, "
              f"{t_mj / t_h:.0f}x faster{mark}")


def rope(n, with_mujoco=True):
    length, mass, damping = 0.18 / n, 0.039 / n, 2e-4
    chain = hfm.Chain(links=n, length=length, mass=mass, damping=damping)
    ref = hfm_path(chain, 0.05, 0.3, 1e-10 if n <= 100 else 1e-9)
    print(f"== rope N = {n}, 0.3 s (reference: hfm rtol {1e-10 if n <= 100 else 1e-9:.0e})")
    for tol in [2e-5, 1e-5, 5e-6, 3e-6, 1e-6, 1e-7]:
        t_h, p = best_of(lambda: hfm_path(chain, 0.05, 0.3, tol), 3)
        e = err(p, ref)
        print(f"hfm auto rtol {tol:.0e}: {t_h * 1e3:.1f} ms, TCP error {e:.2e} m"
              + ("  <- within 1e-5 m" if e <= 1e-5 else ""))
    if with_mujoco:
        flags = chain_flags(n, length, mass, damping)
        try:
            model = mujoco_model(flags, 0.05, mujoco.mjtIntegrator.mjINT_IMPLICITFAST, 1e-5)
        except ValueError as e:
            # MuJoCo's XML reader limits the nesting of elements (1000
            # nested bodies exceed it: "Element nesting is too deep").
            print(f"MuJoCo cannot load the {n}-link model: {str(e).splitlines()[0]}")
            return
        t_mj, p = best_of(lambda: mujoco_path(model, 0.3), 1)
        print(f"MuJoCo implicitfast dt 1e-5: {t_mj * 1e3:.0f} ms, TCP error {err(p, ref):.2e} m")


def first_cycle():
    chain = hfm.Chain()
    t, _ = best_of(lambda: hfm.first_cycle(chain, 0.05), 50)
    print(f"== one first cycle of the rig, 0.05 N m, default tolerance: {t * 1e6:.0f} us")


rig()
rope(30)
rope(100)
rope(1000, with_mujoco="--rope-1000" in sys.argv)
first_cycle()

"""Checks `hfm export` against independent tools (run by .ci/run in a venv).

- MJCF: MuJoCo (PyPI `mujoco`) simulates the exported model with RK4 at
  dt = 1e-5 s; its TCP site must follow `hfm simulate` to 1e-6 m over 0.3 s
  (the paper's rig, 7 unequal links, 5 links with joint springs, 3
  extensible links: slide joints with springs).
- MJCF with pegs (`--obstacle`): two wrap scenarios, one peg struck by the
  middle link and two pegs. MuJoCo's contact is its own soft constraint
  (solref 2e-5 s, critically damped, default solimp), not hfm's spring-damper,
  and the wrap amplifies small differences. So the check is: the TCP follows
  hfm to 1e-6 m until hfm's first contact, and to 1 mm for the 20 ms after
  it (measured: 0.2-0.3 mm; 5-11 mm at 50 ms, where the paths part).
- URDF: `urdf_parser_py` parses the export; damping, masses and joint origins
  must be those given to hfm.

Usage: python check_export.py PATH/TO/hfm
Prints 'N passed, N failed' and exits non-zero on a failure.
"""
import csv
import os
import subprocess
import sys
import tempfile

import mujoco
import numpy as np
from urdf_parser_py.urdf import URDF

HFM = sys.argv[1]
CASES = {
    "paper rig": [],
    "7 unequal links": [
        "--links", "7",
        "--length", "0.03,0.02,0.04,0.025,0.035,0.02,0.03",
        "--mass", "0.01,0.008,0.012,0.006,0.009,0.005,0.007",
        "--damping", "1.5e-4,1e-4,1.2e-4,0.8e-4,1e-4,0.9e-4,1.1e-4",
        "--theta0", "0.1,0.3,0.2,0,-0.1,0,0.5",
        "--torque", "-0.04",
    ],
    # Joint springs (hinge stiffness/springref), one on the motor shaft.
    "springy 5 links": [
        "--links", "5", "--length", "0.036", "--mass", "0.0078",
        "--stiffness", "0.005,0.01,0.004,0.003,0.002",
        "--rest-angle", "0,0.2,-0.1,0.3,0",
        "--theta0", "0.1,0.2,0,0,-0.2",
    ],
    # Extensible links (slide joints with stiffness and damping after each hinge).
    "extensible 3 links": [
        "--axial-stiffness", "300,500,200", "--axial-damping", "0.05",
        "--theta0", "0.1,0.2,0", "--torque", "0.1",
    ],
}
# Pegs the rig (0.05 and 0.1 N m from rest) strikes within 0.3 s.
WRAP_CASES = {
    "one peg, middle link": ["--obstacle", "-0.012,0.09,0.005"],
    "two pegs": ["--obstacle", "-0.012,0.09,0.005", "--obstacle", "0.06,-0.06,0.01",
                 "--torque", "0.1"],
}
passed, failed = 0, 0


def check(name, ok, detail):
    global passed, failed
    print(("ok   " if ok else "FAIL ") + name + ": " + detail)
    if ok:
        passed += 1
    else:
        failed += 1


def hfm(*args):
    subprocess.run([HFM, *args], check=True, stderr=subprocess.DEVNULL)

def mujoco_tcp(xml, times):
    """MuJoCo's TCP (RK4, dt = 1e-5 s) at `times` (multiples of dt)."""
    model = mujoco.MjModel.from_xml_path(xml)
    data = mujoco.MjData(model)
    mujoco.mj_resetDataKeyframe(model, data, 0)
    model.opt.timestep = 1e-5
    model.opt.integrator = mujoco.mjtIntegrator.mjINT_RK4
    site = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_SITE, "tcp")
    out = []
    for k, t in enumerate(times):
        if k > 0:
            mujoco.mj_step(model, data, nstep=int(round((t - times[k - 1]) / 1e-5)))
        mujoco.mj_kinematics(model, data)
        out.append(np.array(data.site_xpos[site][:2]))
    return out


with tempfile.TemporaryDirectory() as tmp:
    for name, flags in CASES.items():
        xml = os.path.join(tmp, "model.xml")
        ref = os.path.join(tmp, "ref.csv")
        hfm("export", "--format", "mjcf", "-o", xml, *flags)
        hfm("simulate", *flags, "--duration", "0.3", "--sample-interval", "0.01",
            "--rtol", "1e-11", "--atol", "1e-11", "-o", ref)
        rows = list(csv.DictReader(open(ref)))
        tcp = mujoco_tcp(xml, [float(r["t"]) for r in rows])
        worst = max(float(np.hypot(p[0] - float(r["x"]), p[1] - float(r["y"])))
                    for p, r in zip(tcp, rows))
        check(f"MuJoCo vs hfm simulate, {name}, 0.3 s", worst < 1e-6, f"max TCP difference {worst:.2e} m")

        urdf = os.path.join(tmp, "model.urdf")
        if "--stiffness" in flags or "--axial-stiffness" in flags:
            # URDF has no joint springs: the export must refuse (exit 2)
            # and write nothing.
            if os.path.exists(urdf):
                os.remove(urdf)
            code = subprocess.run([HFM, "export", "--format", "urdf", "-o", urdf, *flags],
                                  stderr=subprocess.DEVNULL).returncode
            check(f"URDF refused, {name}", code == 2 and not os.path.exists(urdf),
                  f"exit {code}")
            continue
        hfm("export", "--format", "urdf", "-o", urdf, *flags)
        robot = URDF.from_xml_string(open(urdf).read())
        n = int(flags[flags.index("--links") + 1]) if "--links" in flags else 3

        def values(flag, default):
            if flag not in flags:
                return [default] * n
            v = [float(x) for x in flags[flags.index(flag) + 1].split(",")]
            return v * n if len(v) == 1 else v

        lengths, masses, damping = values("--length", 0.06), values("--mass", 0.013), values("--damping", 1.5e-4)
        joints = [j for j in robot.joints if j.type == "continuous"]
        links = {l.name: l for l in robot.links}
        ok = len(joints) == n
        detail = []
        for k, j in enumerate(joints):
            ok &= abs(j.dynamics.damping - damping[k]) < 1e-15
            ok &= abs(links[j.child].inertial.mass - masses[k]) < 1e-15
            want_y = 0.0 if k == 0 else -lengths[k - 1]
            ok &= abs(j.origin.xyz[1] - want_y) < 1e-15 and list(j.axis) == [0, 0, 1]
            ok &= abs(links[j.child].inertial.origin.xyz[1] + 0.5 * lengths[k]) < 1e-15
        detail.append(f"{len(joints)} continuous joints, damping/masses/origins checked")
        check(f"URDF parses with urdf_parser_py, {name}", ok, "; ".join(detail))



with tempfile.TemporaryDirectory() as tmp:
    for name, flags in WRAP_CASES.items():
        xml = os.path.join(tmp, "pegs.xml")
        ref = os.path.join(tmp, "pegs.csv")
        hfm("export", "--format", "mjcf", "-o", xml, *flags)
        # Samples every 1e-5 s find the first touch (the first impact lasts
        # well under a millisecond); the paths are compared every 1 ms.
        hfm("simulate", *flags, "--duration", "0.3", "--sample-interval", "1e-5",
            "--rtol", "1e-10", "--atol", "1e-10", "-o", ref)
        fine = list(csv.DictReader(open(ref)))
        t_on = next(float(r["t"]) for r in fine if r["contacts"] != "0")
        rows = [r for r in fine[::100] if float(r["t"]) <= t_on + 0.02]
        tcp = mujoco_tcp(xml, [float(r["t"]) for r in rows])
        err = [(float(r["t"]), float(np.hypot(p[0] - float(r["x"]), p[1] - float(r["y"]))))
               for p, r in zip(tcp, rows)]
        before = max(e for t, e in err if t < t_on)
        after = max(e for t, e in err if t >= t_on)
        check(f"MuJoCo vs hfm among pegs, {name}, before the first contact (t < {t_on} s)",
              before < 1e-6, f"max TCP difference {before:.2e} m")
        check(f"MuJoCo vs hfm among pegs, {name}, 20 ms after the first contact",
              after < 1e-3, f"max TCP difference {after:.2e} m")

print(f"{passed} passed, {failed} failed")
sys.exit(1 if failed else 0)

"""Checks `hfm export` against independent tools (run by .ci/run in a venv).

- MJCF: MuJoCo (PyPI `mujoco`) simulates the exported model with RK4 at
  dt = 1e-5 s; its TCP site must follow `hfm simulate` to 1e-6 m over 0.3 s.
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


with tempfile.TemporaryDirectory() as tmp:
    for name, flags in CASES.items():
        xml = os.path.join(tmp, "model.xml")
        ref = os.path.join(tmp, "ref.csv")
        hfm("export", "--format", "mjcf", "-o", xml, *flags)
        hfm("simulate", *flags, "--duration", "0.3", "--sample-interval", "0.01",
            "--rtol", "1e-11", "--atol", "1e-11", "-o", ref)
        rows = list(csv.DictReader(open(ref)))
        model = mujoco.MjModel.from_xml_path(xml)
        data = mujoco.MjData(model)
        mujoco.mj_resetDataKeyframe(model, data, 0)
        model.opt.timestep = 1e-5
        model.opt.integrator = mujoco.mjtIntegrator.mjINT_RK4
        site = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_SITE, "tcp")
        worst = 0.0
        for k, row in enumerate(rows):
            if k > 0:
                mujoco.mj_step(model, data, nstep=1000)
            mujoco.mj_kinematics(model, data)
            p = data.site_xpos[site]
            worst = max(worst, float(np.hypot(p[0] - float(row["x"]), p[1] - float(row["y"]))))
        check(f"MuJoCo vs hfm simulate, {name}, 0.3 s", worst < 1e-6, f"max TCP difference {worst:.2e} m")

        urdf = os.path.join(tmp, "model.urdf")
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

print(f"{passed} passed, {failed} failed")
sys.exit(1 if failed else 0)

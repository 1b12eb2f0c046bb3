"""A short tour of the hfm Python package (build it first: see crates/hfm-py).

Run: python examples/python/notebook_style.py
"""

import numpy as np

import hfm

# The paper's rig: 3 links of 0.06 m and 0.013 kg, joint damping 1.5e-4 N m s/rad.
chain = hfm.Chain()
print(chain)
print(f"reach {chain.reach:.3f} m, total mass {chain.total_mass:.3f} kg")

# One run at 0.05 N m for 0.5 s, sampled every millisecond.
run = hfm.simulate(chain, torque=0.05, duration=0.5)
print(f"\nsimulate: {len(run['t'])} samples, method {run['method']}, {run['steps']} steps")
print(f"  TCP at t = {run['t'][-1]} s: ({run['x'][-1]:.5f}, {run['y'][-1]:.5f}) m, "
      f"phi = {run['phi'][-1]:.4f} rad, energy {run['energy'][-1]:.3e} J")
print(f"  link angles at the end: {np.round(run['theta'][-1], 4)} rad")

# The family of first-cycle paths (paper Fig. 3), traced in parallel.
torques = np.geomspace(0.01, 0.3, 8)
print("\nsweep: torque (N m)  cycle time (s)  min radius (m)")
family = hfm.sweep(chain, torques)
for m in family["paths"]:
    print(f"  {m['torque']:10.4f}  {m['cycle_time']:14.4f}  {m['min_radius']['r']:14.5f}")
print(f"  non-intersecting window 0..{family['non_intersecting_window']['to_deg']:.1f} deg")

# How much of the ideal disk the four rest starts reach with |tau| <= 0.3 N m.
cov = hfm.coverage(chain, start_sets_deg=[[0, 90, 180, 270]], torque_range=(-0.3, 0.3), grid=200)
[four] = cov["sets"]
per_start = [round(100 * p["coverage"], 1) for p in four["per_start"]]
print(f"\ncoverage {100 * four['coverage']:.1f} % of the disk "
      f"(per start {per_start} %, {cov['torques_evaluated']} torques)")

# The torque that brings the TCP through a point, and one that is out of reach.
for target in [(0.05, -0.10), (0.3, 0.0)]:
    try:
        sols = hfm.reach(chain, target)
        for s in sols:
            print(f"reach {target}: torque {s['torque']:.6f} N m from {s['start']} deg, "
                  f"arrives at t = {s['time']:.4f} s (miss {s['distance']:.1e} m)")
    except hfm.Unreachable as e:
        print(f"reach {target}: unreachable - {e}")

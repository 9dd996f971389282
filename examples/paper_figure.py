#!/usr/bin/env python3
"""The paper's Figs. 3 and 4 (section 2.1, first root) through `import massx`, with matplotlib.

Usage: examples/paper_figure.py [OUT.png]   (default fig-2.1-root1.png)
With PYTHONPATH=build/release/python when massx is not installed (cmake --install).

The drift-stopping throw at t_e = 0 of configs/paper-2.1.json (the first root, s = 4.4386), its
exchange in the orbit plane (Fig. 3), and the relative trajectory afterwards (Fig. 4): closed,
since the drift is stopped. Frame: the paper's, x along-track, z radial (m).
"""
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt

import massx

here = os.path.dirname(os.path.abspath(__file__))
sc = massx.Scenario.load(os.path.join(here, "..", "configs", "paper-2.1.json"))
r = massx.solve_drift_stop(sc, roots=1, te=0, trajectory=True)
root, traj = r["solutions"][0], r["trajectory"]
print(f"first root: t_m = {root['t_m']:.4f} s, s = {root['s']:.4f}, |dv| = {root['dv_norm']:.6f} m/s")

fig, (a, b) = plt.subplots(1, 2, figsize=(11, 5))
for body in ("thrower", "payload", "catcher"):
    p = traj[body]["position"]
    a.plot(p[:, 0], p[:, 2], label=body)
a.set(title="the exchange (Fig. 3)", xlabel="x, along-track [m]", ylabel="z, radial [m]")
a.legend()
rel = traj["relative"]["position"]
b.plot(rel[:, 0], rel[:, 2])
b.set(title="relative trajectory afterwards (Fig. 4)", xlabel="x [m]", ylabel="z [m]")
for ax in (a, b):
    ax.set_aspect("equal", adjustable="datalim")
    ax.grid(True)
out = sys.argv[1] if len(sys.argv) > 1 else "fig-2.1-root1.png"
fig.savefig(out, dpi=120, bbox_inches="tight")
print("wrote", out)

#!/usr/bin/env python3
"""A small study through `import massx`: the cheapest drift stop over the payload mass.

Usage: examples/mass_study.py [OUT.png]   (with PYTHONPATH=build/release/python if not installed)

Around the paper's section 3 (configs/paper-3.json, M = 20 kg), |dv| of the cheapest
drift-stopping throw (optimize min-dv) for payloads of 0.25 to 5 kg, beside the closed-form
along-track part dvx* = omega M_t M_c (C1_t - C1_c) / (m (M_t + M_c + m)) that every
drift-stopping throw has (one vectorised call). Lighter payloads must be thrown faster.
"""
import os
import sys

import numpy as np

import massx

here = os.path.dirname(os.path.abspath(__file__))
base = massx.Scenario.load(os.path.join(here, "..", "configs", "paper-3.json"))
masses = np.geomspace(0.25, 5, 12)

dvx = massx.drift_stop_dvx(base, masses)  # vectorised, m/s
d = base.to_dict()
best = []
for m in masses:
    d["payload"]["mass"] = float(m)
    best.append(massx.optimize(massx.Scenario.from_dict(d), "min-dv")["best"]["dv_norm"])

print(f"{'m [kg]':>8} {'|dv| min [m/s]':>15} {'|dvx*| [m/s]':>13}")
for m, v, x in zip(masses, best, dvx):
    print(f"{m:8.3f} {v:15.6f} {abs(x):13.6f}")

if len(sys.argv) > 1:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    plt.loglog(masses, best, "o-", label="|dv|, cheapest drift stop (optimize min-dv)")
    plt.loglog(masses, np.abs(dvx), "--", label="|dvx*|, its along-track part (closed form)")
    plt.xlabel("payload mass m [kg]")
    plt.ylabel("m/s")
    plt.legend()
    plt.grid(True, which="both")
    plt.savefig(sys.argv[1], dpi=120, bbox_inches="tight")
    print("wrote", sys.argv[1])

#!/usr/bin/env python3
"""The paper's plans flown in truth over the reference orbit's inclination (docs/truth.md figure).

Usage: truth_inclination.py --massx BIN --root DIR --out FIG.png [--rows ROWS.jsonl] [--step DEG]
For each plan of the paper (2.1 first root, 3.1, 3.2, 3.3) runs a `massx sweep` of
`truth --plan PLAN` (two-body + J2) over orbit.inclination_deg from 0 to 180 deg, and draws the
payload's miss at the catch and the drift per revolution after it (had the payload been caught
wherever it was at t_m: a 1 km capture radius) against the inclination, with
the two-body value (which does not depend on the inclination) as a dashed line of the same colour.
The capture radius (errors.capture_radius of the scenario) is marked on the miss panel."""

import argparse
import json
import os
import subprocess
import sys
import tempfile

PLANS = [("2.1 first root", "paper-2.1.json", "drift-stop"),
         ("3.1 closest", "paper-3.json", "closest"),
         ("3.2 min-dv", "paper-3.json", "min-dv"),
         ("3.3 min-time", "paper-3.3.json", "min-time")]
POINTER = "/orbit/inclination_deg"


def massx_json(massx, *args):
    p = subprocess.run([massx, *map(str, args)], capture_output=True, text=True, timeout=600)
    if p.returncode != 0:
        sys.exit(f"truth_inclination: massx {' '.join(map(str, args))} failed ({p.returncode}): {p.stderr}")
    return p.stdout


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--massx", required=True)
    ap.add_argument("--root", required=True)
    ap.add_argument("--out", required=True)
    ap.add_argument("--rows", help="also keep the sweep rows (JSON lines, one sweep after another)")
    ap.add_argument("--step", type=float, default=5.0, help="inclination step, deg (default 5)")
    a = ap.parse_args()
    if not (0 < a.step <= 90):
        sys.exit(f"truth_inclination: --step must be in (0, 90], got {a.step}")
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    tmp = tempfile.mkdtemp(prefix="massx-inclination-")
    n = int(round(180 / a.step)) + 1
    curves = []
    capture = None
    all_rows = []
    for label, cfg, plan in PLANS:
        with open(os.path.join(a.root, "configs", cfg)) as f:
            sc = json.load(f)
        sc["orbit"]["inclination_deg"] = 51.6  # the sweep sets it; the pointer must exist
        capture = sc.get("errors", {}).get("capture_radius", 1.0)
        # the drift panel is a what-if: the drift had the payload been caught wherever it is at
        # t_m (a 1 km capture radius); with the scenario's own radius a missed payload is lost and
        # the satellites drift apart by the thrower's recoil alone (docs/truth.md, the table)
        sc.setdefault("errors", {})["capture_radius"] = 1000.0
        base = os.path.join(tmp, f"base-{plan}.json")
        with open(base, "w") as f:
            json.dump(sc, f)
        grid = os.path.join(tmp, f"grid-{plan}.json")
        with open(grid, "w") as f:
            json.dump({"base": os.path.basename(base), "command": ["truth", "--plan", plan],
                       "axes": [{"pointer": POINTER, "linspace": [0, 180, n]}]}, f)
        rows = [json.loads(l) for l in massx_json(a.massx, "sweep", grid, "--jobs", 2).splitlines() if l.strip()]
        all_rows += rows
        ok = sorted((r["values"][POINTER], r["results"]["truth_miss_norm"], r["results"]["truth_drift_per_rev"])
                    for r in rows if r.get("status") == "ok")
        if len(ok) != len(rows):
            sys.exit(f"truth_inclination: {len(rows) - len(ok)} points of {label} were not answered")
        two = json.loads(massx_json(a.massx, "truth", base, "--plan", plan, "--gravity", "two-body", "--json"))
        curves.append((label, ok, two["truth"]["miss_norm"], two["truth"]["drift_per_rev"]))
    if a.rows:
        with open(a.rows, "w") as f:
            for r in all_rows:
                f.write(json.dumps(r) + "\n")

    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(11, 4.2))
    for k, (label, ok, miss2, drift2) in enumerate(curves):
        c = f"C{k}"
        inc = [p[0] for p in ok]
        ax1.plot(inc, [p[1] for p in ok], color=c, label=f"{label}, two-body + J2")
        ax1.axhline(miss2, color=c, ls="--", lw=0.9)
        ax2.plot(inc, [p[2] for p in ok], color=c, label=label)
        ax2.axhline(drift2, color=c, ls="--", lw=0.9)
    if capture:
        ax1.axhline(capture, color="k", lw=1.2, ls=":", label=f"capture radius {capture:g} m")
    ax1.set_yscale("log")
    ax1.set_ylabel("payload's miss at the catch [m]")
    ax2.set_ylabel("drift after the catch, had it been made [m/rev]")
    for ax in (ax1, ax2):
        ax.set_xlabel("inclination of the reference orbit [deg]")
        ax.set_xticks(range(0, 181, 30))
        ax.grid(True, alpha=0.3)
    ax1.legend(fontsize=7, loc="lower right")
    ax1.set_title("miss (dashed: two-body, the same at every inclination)", fontsize=9)
    ax2.set_title("drift the CW plan meant to stop (dashed: two-body)", fontsize=9)
    fig.suptitle("The paper's CW plans flown in two-body + J2 gravity (528 km, massx truth)")
    fig.tight_layout()
    fig.savefig(a.out, dpi=120)
    print(f"truth_inclination: wrote {a.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())

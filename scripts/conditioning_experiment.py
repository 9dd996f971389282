#!/usr/bin/env python3
"""Seeded reproduction of issue 25 item 11: random drift-stop plans flown with
`massx truth --plan drift-stop --retarget`, and which property of the CW throw tells the plans
that cannot be retargeted from those that can.

    scripts/conditioning_experiment.py [--massx build/release/bin/massx] [--cases 60] [--seed 25]

Each case: a reference orbit at 400-800 km, inclination 0-180 deg; catcher at rest at the
origin, thrower given by its relative orbit (along-track offset 20-300 m either side, drift
0.5-5 m per revolution either way, A and B 0-50 m, random phases); masses 5-50 kg, payload
0.1-2 kg; search.flight_time [lo, lo + 2 periods] with lo uniform in [0, 1.5] periods. The plan
is the first drift-stopping catch in that window of a throw at throw.t_e, uniform in the first
period (solve-drift-stop's
first root, as truth --plan drift-stop takes it). For every case the script computes, by its own CW formulas in plain Python (no massx code), the
singular values of the CW block Phi_rv(tau) over the plan's flight, the throw's |dv| and the
miss per second of throw-time error |Phi_vv(tau) dv|, and prints the best split of the
failures by each candidate quantity, the failure rate by condition number, and the cases with
the retarget's outcome. Deterministic for a seed.

The default random plans almost all retarget; the failures of issue 25 item 11 are near the
singular flight, which --near-singular samples. The figures of massx's
ill_conditioned_threshold (throw.hpp, docs/conditioning.md) come from
    scripts/conditioning_experiment.py --cases 400 --seed 25 --near-singular 0.05
    scripts/conditioning_experiment.py --cases 400 --seed 26 --near-singular 0.3
"""

import argparse
import json
import math
import os
import subprocess
import sys
import tempfile

import random

R_E = 6378136.3
MU = 3.986004418e14


def singular_values(tau, w):
    """Singular values (largest first) of the CW block Phi_rv(tau), paper frame (x along-track,
    y cross-track, z radial out), from the textbook closed form (Clohessy & Wiltshire 1960):
    in plane [[4s - 3u, -2(1 - c)], [2(1 - c), s]] / w (its singular values from the
    eigenvalues of M^T M), out of plane s / w. Independent of massx."""
    u = w * tau
    s, c = math.sin(u), math.cos(u)
    a, b, d, e = (4 * s - 3 * u) / w, -2 * (1 - c) / w, 2 * (1 - c) / w, s / w
    p, q, r = a * a + d * d, a * b + d * e, b * b + e * e  # M^T M = [[p, q], [q, r]]
    mid, rad = 0.5 * (p + r), math.hypot(0.5 * (p - r), q)
    sv = [math.sqrt(mid + rad), math.sqrt(max(0.0, mid - rad)), abs(s / w)]
    return sorted(sv, reverse=True)


def miss_per_te(tau, w, dv):
    """|Phi_vv(tau) dv|: the miss per second of throw-time error at fixed dv and t_m, m/s."""
    u = w * tau
    s, c = math.sin(u), math.cos(u)
    x, y, z = dv
    return math.sqrt(((4 * c - 3) * x - 2 * s * z) ** 2 + (c * y) ** 2 + (2 * s * x + c * z) ** 2)


def singular_flight_angle():
    """The first in-plane singular flight after u = 2 pi: 3u sin u = 8(1 - cos u) with
    sin(u/2) != 0, i.e. tan(u/2) = 3u/8, by bisection on (2 pi, 3 pi)."""
    f = lambda u: math.tan(0.5 * u) - 3.0 * u / 8.0
    lo, hi = 2 * math.pi + 1e-9, 3 * math.pi - 1e-9  # f(lo) < 0 < f(hi)
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if f(mid) < 0 else (lo, mid)
    return 0.5 * (lo + hi)


def random_case(rng, k, near_singular=0.0):
    alt = rng.uniform(400e3, 800e3)
    side = rng.choice([-1.0, 1.0])
    rel = {"along_track_offset": float(side * rng.uniform(20, 300)),
           "drift_per_rev": float(rng.choice([-1.0, 1.0]) * rng.uniform(0.5, 5)),
           "A": float(rng.uniform(0, 50)), "B": float(rng.uniform(0, 50)),
           "phi_deg": float(rng.uniform(0, 360)), "psi_deg": float(rng.uniform(0, 360))}
    per = 2 * math.pi * math.sqrt((R_E + alt) ** 3 / MU)
    lo = rng.uniform(0, 1.5) * per
    window = [lo, lo + 2 * per]
    if near_singular > 0.0:
        # a flight at a distance from the singular one log-uniform in [1e-4, near_singular]
        # periods, either side; the throw time is then chosen where a root has that flight
        tau = singular_flight_angle() / (2 * math.pi) * per
        off = rng.choice([-1.0, 1.0]) * math.exp(rng.uniform(math.log(1e-4), math.log(near_singular)))
        window = [tau + off * per, tau + (off + 1e-3) * per]
    return {"name": f"cond-{k}", "frame": "paper",
            "throw": {"t_e": rng.uniform(0, 1) * per},
            "search": {"flight_time": window},
            "orbit": {"altitude": float(alt), "inclination_deg": float(rng.uniform(0, 180))},
            "thrower": {"mass": float(rng.uniform(5, 50)), "relative_orbit": rel},
            "catcher": {"mass": float(rng.uniform(5, 50))},
            "payload": {"mass": float(rng.uniform(0.1, 2))}}


def run(massx, args):
    p = subprocess.run([massx] + args, capture_output=True, text=True)
    return p.returncode, p.stdout, p.stderr


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--massx", default="build/release/bin/massx")
    ap.add_argument("--cases", type=int, default=60)
    ap.add_argument("--seed", type=int, default=25)
    ap.add_argument("--near-singular", type=float, default=0.0, metavar="REVS",
                    help="flights up to REVS periods from the singular flight tan(u/2) = 3u/8 "
                         "(1.407 rev): search.flight_time a window of 1e-3 periods at a distance "
                         "log-uniform in [1e-4, REVS] periods from it, either side, and throw.t_e "
                         "where a drift-stopping flight lies in it (optimize min-time)")
    ap.add_argument("--json", action="store_true", help="print the rows as JSON lines")
    ap.add_argument("--threshold", type=float, default=1000.0,
                    help="condition number at which the summary splits (massx's ill_conditioned_threshold)")
    a = ap.parse_args()
    rng = random.Random(a.seed)
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        for k in range(a.cases):
            sc = random_case(rng, k, a.near_singular)
            path = os.path.join(tmp, f"case{k}.json")
            with open(path, "w") as f:
                json.dump(sc, f)
            if a.near_singular > 0.0:
                # the throw time at which a drift-stopping flight lies in the narrow window
                rc, out, err = run(a.massx, ["optimize", "min-time", path, "--json"])
                if rc == 0:
                    sc["throw"]["t_e"] = json.loads(out)["best"]["t_e"]
                    with open(path, "w") as f:
                        json.dump(sc, f)
            rc, out, err = run(a.massx, ["solve-drift-stop", path, "--roots", "1", "--json"])
            if rc != 0:
                rows.append({"case": k, "plan": "none", "rc": rc})
                continue
            root = json.loads(out)["solutions"][0]
            w = json.loads(out)["mean_motion"]
            tau = root["flight_time"]
            dv = root["dv"]
            sv = singular_values(tau, w)
            # the CW drift's slope in the catch time, by central differences of massx exchange
            h = 1e-4 / w
            drifts = []
            for tm in (root["t_m"] - h, root["t_m"] + h):
                rc, out, err = run(a.massx, ["exchange", path, "--te", repr(root["t_e"]), "--tm", repr(tm), "--json"])
                drifts.append(json.loads(out)["after"]["relative"]["drift_per_rev"] if rc == 0 else math.nan)
            rc, out, err = run(a.massx, ["truth", path, "--plan", "drift-stop", "--retarget", "--json"])
            rt = json.loads(out).get("retarget", {}) if out.strip() else {}
            u = w * tau
            rows.append({
                "case": k, "rc": rc, "status": rt.get("status", "?"),
                "reason": err.strip().splitlines()[-1] if rc else "",
                "rev": tau * w / (2 * math.pi),
                "delta": 3 * u * math.sin(u) - 8 * (1 - math.cos(u)),
                "dv": math.hypot(*dv),
                "sigma_max": sv[0], "sigma_min": sv[-1],
                "cond": sv[0] / sv[-1],
                "miss_per_te": miss_per_te(tau, w, dv),
                "ddrift_dtm": abs(drifts[1] - drifts[0]) / (2 * h),
                "sensitivity": root.get("conditioning", {}),
            })
    if a.json:
        for r in rows:
            print(json.dumps(r))
        return 0
    planned = [r for r in rows if "rev" in r]
    failed = [r for r in planned if r["rc"] == 1]
    print(f"{len(rows)} cases (seed {a.seed}): {len(rows) - len(planned)} without a drift-stop root in "
          f"the window; of {len(planned)} plans {len(failed)} not retargeted (exit 1), "
          f"{sum(1 for r in planned if r['rc'] == 0)} retargeted, "
          f"{sum(1 for r in planned if r['rc'] not in (0, 1))} other")
    keys = ["sigma_max", "sigma_min", "cond", "dv", "miss_per_te", "ddrift_dtm", "rev"]
    for key in keys:
        ok = sorted(r[key] for r in planned if r["rc"] == 0)
        bad = sorted(r[key] for r in failed)
        if not ok or not bad:
            continue
        # the best threshold on this quantity: fewest cases on the wrong side
        vals = sorted(set(ok + bad))
        best = None
        for t in vals:
            for hi_fails in (True, False):
                wrong = (sum(v >= t for v in ok) + sum(v < t for v in bad)) if hi_fails else \
                        (sum(v <= t for v in ok) + sum(v > t for v in bad))
                if best is None or wrong < best[0]:
                    best = (wrong, t, hi_fails)
        print(f"  {key:12s} retargeted {ok[0]:.4g} .. {ok[-1]:.4g}; failed {bad[0]:.4g} .. {bad[-1]:.4g}; "
              f"best split {'>=' if best[2] else '<='} {best[1]:.4g} fails: {best[0]} misclassified")
    # the failure rate by condition number: what massx's ill_conditioned_threshold is chosen from
    edges = [1.0, 100.0, 300.0, 1000.0, 3000.0, 10000.0, math.inf]
    print("  retarget failures by condition number sigma_max/sigma_min (in-plane) of Phi_rv:")
    for lo, hi in zip(edges, edges[1:]):
        sel = [r for r in planned if lo <= r["cond"] < hi]
        print(f"    [{lo:g}, {hi:g}): {sum(r['rc'] == 1 for r in sel)} of {len(sel)} not retargeted")
    for lo, hi in ((1.0, a.threshold), (a.threshold, math.inf)):
        sel = [r for r in planned if lo <= r["cond"] < hi]
        nf = sum(r["rc"] == 1 for r in sel)
        print(f"    cond {'<' if hi == a.threshold else '>='} {a.threshold:g}: {nf} of {len(sel)} not retargeted"
              f" ({100.0 * nf / max(1, len(sel)):.0f}%)")
    print(f"  {'case':>4} {'rc':>2} {'rev':>7} {'|dv|':>9} {'smax':>10} {'smin':>10} {'cond':>10} "
          f"{'|dmiss/dte|':>11} {'|ddrift/dtm|':>12}  reason")
    for r in sorted(rows, key=lambda r: r.get("sigma_min", 0)):
        if "rev" not in r:
            print(f"  {r['case']:>4} {r['rc']:>2} no plan")
            continue
        print(f"  {r['case']:>4} {r['rc']:>2} {r['rev']:7.4f} {r['dv']:9.4f} {r['sigma_max']:10.1f} "
              f"{r['sigma_min']:10.2f} {r['cond']:10.1f} {r['miss_per_te']:11.4f} {r['ddrift_dtm']:12.4g}  {r['reason'][:70]}")
    return 0


if __name__ == "__main__":
    sys.exit(main())

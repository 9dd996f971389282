#!/usr/bin/env python3
"""Benchmark of `import massx` (issue 15): medians, and each baseline measured in the same run.

Usage: PYTHONPATH=build/release/python /usr/bin/python3 bench/python_bench.py [--rounds R] [--massx CLI]

1. A call's overhead over the library: massx.exchange(sc, te=1806, tm=2424) from Python against
   the same library call run_command in C++ (massx._library_seconds, the words parsed once), and
   against what a notebook does without the module (the massx CLI in a subprocess, JSON parsed).
2. The throw's dv over 10^6 pairs (t_e, t_m): massx.throw_dv against a vectorised NumPy
   implementation of the same formula, eq. (8) with the closed-form CW state transition matrix.
   The two are checked to agree before any timing. Each of R rounds (default 7) times both back
   to back; the figure is the median of the rounds' ratios (the machine is shared).
"""
import argparse
import json
import os
import statistics
import subprocess
import sys
import time

import numpy as np

import massx

ap = argparse.ArgumentParser()
ap.add_argument("--rounds", type=int, default=7)
ap.add_argument("--massx", default=os.path.join(os.path.dirname(massx.__file__), "..", "bin", "massx"))
ap.add_argument("--pairs", type=int, default=1_000_000)
a = ap.parse_args()
root = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..")
cfg = os.path.join(root, "configs", "paper-3.json")
sc = massx.Scenario.load(cfg)
with open(cfg) as f:
    d = json.load(f)


def median_seconds(f, n):
    ts = []
    for _ in range(n):
        t0 = time.perf_counter()
        f()
        ts.append(time.perf_counter() - t0)
    return statistics.median(ts)


# ---- 1. call overhead --------------------------------------------------------------------------
words = ["exchange", "--te", "1806", "--tm", "2424"]
assert massx.exchange(sc, te=1806, tm=2424)["throw"]["dv"] == json.loads(
    subprocess.run([a.massx, "exchange", cfg, "--te", "1806", "--tm", "2424", "--json"],
                   capture_output=True, text=True, check=True).stdout)["throw"]["dv"]
rows = []
for r in range(a.rounds):
    # interleaved blocks of 200 calls, so that the three see the same machine
    lib_t, parse_t, py_t = [], [], []
    for _ in range(10):
        lib_t += massx._library_seconds(sc, words, 200)
        parse_t += massx._library_seconds(sc, words, 200, parse=True)
        for _ in range(200):
            t0 = time.perf_counter()
            massx.exchange(sc, te=1806, tm=2424)
            py_t.append(time.perf_counter() - t0)
    lib, lib_parse, py = (statistics.median(x) for x in (lib_t, parse_t, py_t))
    cli = median_seconds(lambda: json.loads(subprocess.run(
        [a.massx, "exchange", cfg, "--te", "1806", "--tm", "2424", "--json"],
        capture_output=True, text=True, check=True).stdout), 30)
    rows.append((lib, lib_parse, py, cli))
    print(f"round {r + 1}: library {lib * 1e6:.1f} us, parsed {lib_parse * 1e6:.1f} us, "
          f"Python {py * 1e6:.1f} us, CLI {cli * 1e3:.1f} ms", flush=True)
lib = statistics.median(x[0] for x in rows)
lib_parse = statistics.median(x[1] for x in rows)
py = statistics.median(x[2] for x in rows)
cli = statistics.median(x[3] for x in rows)
over = statistics.median(x[2] - x[0] for x in rows)
parse = statistics.median(x[1] - x[0] for x in rows)
print("== exchange configs/paper-3.json --te 1806 --tm 2424 (JSON report), medians of "
      f"{a.rounds} rounds (2000 calls each, interleaved; CLI 30 runs)")
print(f"library run_command in C++:         {lib * 1e6:9.1f} us")
print(f"  with the words parsed by CLI11:  {lib_parse * 1e6:9.1f} us   (parsing: {parse * 1e6:.1f} us)")
print(f"massx.exchange from Python:         {py * 1e6:9.1f} us   overhead {over * 1e6:.1f} us "
      f"(median of the rounds' differences; {statistics.median(x[2] / x[0] for x in rows):.2f}x the library call)")
print(f"massx CLI in a subprocess + json:   {cli * 1e6:9.1f} us   "
      f"({statistics.median(x[3] / x[2] for x in rows):.0f}x the Python call)")

# ---- 2. vectorised dv ----------------------------------------------------------------------------


def stm_rows(u, w):
    """The closed-form CW state transition matrix (paper frame; Clohessy & Wiltshire 1960) as
    a dict of its non-zero entries (i, j) -> array over u = w tau."""
    s, c = np.sin(u), np.cos(u)
    omc = 2.0 * np.sin(0.5 * u) ** 2
    return {(0, 0): 1.0, (0, 2): 6.0 * (s - u), (0, 3): (4.0 * s - 3.0 * u) / w, (0, 5): -2.0 * omc / w,
            (1, 1): c, (1, 4): s / w,
            (2, 2): 1.0 + 3.0 * omc, (2, 3): 2.0 * omc / w, (2, 5): s / w,
            (3, 2): -6.0 * w * omc, (3, 3): 1.0 - 4.0 * omc, (3, 5): -2.0 * s,
            (4, 1): -w * s, (4, 4): c,
            (5, 2): 3.0 * w * s, (5, 3): 2.0 * s, (5, 5): c}


def apply(phi, x0, rows):
    return [sum(v * x0[j] for (i, j), v in phi.items() if i == r) for r in rows]


def throw_dv_numpy(te, tm):
    """Eq. (8): Phi_rv(tau) v_s = r_c(t_m) - Phi_rr(tau) r_t(t_e), vectorised over the pairs."""
    w, t0 = d["orbit"]["mean_motion"], d.get("epoch", 0.0)
    xt0 = np.array(d["thrower"]["position"] + d["thrower"]["velocity"], float)
    c = d.get("catcher", {})
    xc0 = np.array(c.get("position", [0.0] * 3) + c.get("velocity", [0.0] * 3), float)
    xt = apply(stm_rows(w * (te - t0), w), xt0, range(6))        # thrower at t_e
    rc = apply(stm_rows(w * (tm - t0), w), xc0, range(3))        # catcher at t_m
    u = w * (tm - te)
    s, omc = np.sin(u), 2.0 * np.sin(0.5 * u) ** 2
    bx = rc[0] - (xt[0] + 6.0 * (s - u) * xt[2])
    by = rc[1] - np.cos(u) * xt[1]
    bz = rc[2] - (1.0 + 3.0 * omc) * xt[2]
    a11, a13, a31, a33 = (4.0 * s - 3.0 * u) / w, -2.0 * omc / w, 2.0 * omc / w, s / w
    det = a11 * a33 - a13 * a31
    vx = (a33 * bx - a13 * bz) / det
    vz = (a11 * bz - a31 * bx) / det
    vy = w * by / s
    return np.stack([vx - xt[3], vy - xt[4], vz - xt[5]], axis=-1)


per = 2 * np.pi / sc.mean_motion
rng = np.random.default_rng(1220202343)
te = sc.epoch + rng.uniform(0, per, a.pairs)
tm = te + rng.uniform(0.05, 0.95, a.pairs) * per
mine, ref = massx.throw_dv(sc, te, tm), throw_dv_numpy(te, tm)
scale = np.abs(ref).max(axis=1)
err = (np.abs(mine - ref).max(axis=1) / scale).max()
assert err < 1e-8, f"massx.throw_dv and the NumPy baseline disagree: {err}"
rows = []
for r in range(a.rounds):
    m = median_seconds(lambda: massx.throw_dv(sc, te, tm), 3)
    b = median_seconds(lambda: throw_dv_numpy(te, tm), 3)
    rows.append((m, b))
m = statistics.median(x[0] for x in rows)
b = statistics.median(x[1] for x in rows)
ratio = statistics.median(x[1] / x[0] for x in rows)
print("rounds (ms, massx / NumPy): " + ", ".join(f"{1e3 * x[0]:.0f}/{1e3 * x[1]:.0f}" for x in rows))
print(f"== throw dv over {a.pairs:.0e} pairs (t_e, t_m), configs/paper-3.json, medians of {a.rounds} rounds "
      f"(agreement: max relative difference {err:.1e})")
print(f"massx.throw_dv:                     {m * 1e3:9.1f} ms   ({m / a.pairs * 1e9:.0f} ns per pair)")
print(f"NumPy, the same formula:            {b * 1e3:9.1f} ms   ({b / a.pairs * 1e9:.0f} ns per pair)")
print(f"NumPy / massx, median of the rounds' ratios: {ratio:.2f}x")
sys.exit(0)

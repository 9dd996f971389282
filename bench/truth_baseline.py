#!/usr/bin/python3
"""Baseline for issue 12's benchmark: one CW plan flown in two-body + J2 gravity, with its
10-revolution drift, written the way a competent numpy/scipy user would write it.

Same job as massx::fly_plan (lib/include/massx/truth.hpp), sharing no code with it:
  * reference point on the circular orbit of radius r = (mu/omega^2)^(1/3), inclination i,
    RAAN, argument of latitude u0; each body's CW state (paper frame: x along-track,
    y orbit normal, z radial) mapped to inertial space rectilinearly:
        r = r_ref + rho,   v = v_ref + rho_dot + omega e_n x rho;
  * gravity: two-body + J2 (mu = 3.986004418e14, R = 6378136.3, J2 = 1.0826266835e-3);
  * all bodies of a phase integrated as ONE scipy solve_ivp(method="DOP853", rtol=1e-12,
    atol=1e-12 r) system with a vectorised right-hand side (no Python loop over bodies):
      epoch -> t_e: thrower, catcher;  t_e -> t_m: thrower, catcher, payload;
      t_m -> t_m + 10 T: thrower, catcher (with the payload), sampled 40 times per revolution
      through t_eval;
  * momentum: the payload leaves with the thrower's velocity + dv (dv in the reference axes at
    t_e), the thrower recoils by -(m/M_t) dv; at t_m the payload merges inelastically with the
    catcher; the miss is payload - catcher at t_m;
  * drift: along-track separation = |r_c| * signed angle from catcher to thrower about the
    catcher's orbit normal; np.linalg.lstsq fit of a constant, a line and two harmonics of the
    period; drift per rev = -slope per revolution.

Usage (from the repository root):
    /usr/bin/python3 bench/truth_baseline.py [--scenario configs/paper-2.1-iss.json]
        [--massx build/release/bin/massx] [--runs 9] [--revs 10]
With --massx, the plan (t_e, t_m, dv) is taken from `massx truth SCENARIO --plan drift-stop
--json` and the baseline's miss norm and drift are compared with massx's (relative
differences printed; exit 1 if either exceeds --agree, default 1e-5). Without it, the plan is
the §2.1 first root printed by that command (17 digits).
Prints "BASELINE TIMING: median = X s over N runs" for scripts/bench.sh.
"""
import argparse
import json
import math
import statistics
import subprocess
import sys
import time

import numpy as np
from scipy.integrate import solve_ivp

MU = 3.986004418e14
R_EARTH = 6378136.3
J2 = 1.0826266835e-3
RTOL = 1e-12
SAMPLES_PER_REV = 40

# The plan that massx's drift-stop solver gives for configs/paper-2.1-iss.json (first root).
DEFAULT_PLAN = {"t_e": 0.0, "t_m": 8070.199152320978,
                "dv": [0.10731707317072853, 0.010868908970176325, -0.8407712824904005]}


class Reference:
    """The circular reference orbit and the CW <-> inertial map of truth.hpp."""

    def __init__(self, omega, inc, raan, u0, epoch, mu=MU):
        self.mu = mu
        self.radius = (mu / omega**2) ** (1.0 / 3.0)
        self.omega = math.sqrt(mu / self.radius**3)  # as ReferenceOrbit::omega()
        self.u0, self.epoch = u0, epoch
        cO, sO, ci, si = math.cos(raan), math.sin(raan), math.cos(inc), math.sin(inc)
        self.P = np.array([cO, sO, 0.0])
        self.Q = np.array([-sO * ci, cO * ci, si])
        self.en = np.array([sO * si, -cO * si, ci])

    def axes(self, t):
        u = self.u0 + self.omega * (t - self.epoch)
        er = math.cos(u) * self.P + math.sin(u) * self.Q
        et = -math.sin(u) * self.P + math.cos(u) * self.Q
        return er, et, self.en

    def paper_to_inertial(self, t, d):
        er, et, en = self.axes(t)
        return d[2] * er + d[0] * et + d[1] * en

    def cw_to_inertial(self, t, cw):
        er, et, en = self.axes(t)
        rho = cw[2] * er + cw[0] * et + cw[1] * en
        rho_dot = cw[5] * er + cw[3] * et + cw[4] * en
        r = self.radius * er + rho
        v = self.radius * self.omega * et + rho_dot + self.omega * np.cross(en, rho)
        return np.concatenate([r, v])


def rhs(t, y):
    """Two-body + J2 for n bodies at once: y = (r1, v1, r2, v2, ...), vectorised over bodies."""
    s = y.reshape(-1, 6)
    r = s[:, :3]
    x, yy, z = r[:, 0], r[:, 1], r[:, 2]
    r2 = x * x + yy * yy + z * z
    rn = np.sqrt(r2)
    k0 = -MU / (r2 * rn)
    kj = (-1.5 * J2 * MU * R_EARTH * R_EARTH) / (r2 * r2 * rn)
    q = 5.0 * z * z / r2
    c = k0 + kj * (1.0 - q)
    out = np.empty_like(s)
    out[:, :3] = s[:, 3:]
    out[:, 3] = c * x
    out[:, 4] = c * yy
    out[:, 5] = (k0 + kj * (3.0 - q)) * z
    return out.ravel()


def integrate(y0, t0, t1, atol, t_eval=None):
    sol = solve_ivp(rhs, (t0, t1), y0, method="DOP853", rtol=RTOL, atol=atol, t_eval=t_eval)
    if not sol.success:
        raise RuntimeError(f"solve_ivp failed: {sol.message}")
    return sol


def fly_plan(ref, problem, t_e, t_m, dv, revs):
    """The whole flight: epoch -> t_e -> t_m -> revs revolutions. Returns (miss_norm, drift,
    number of right-hand-side evaluations)."""
    atol = RTOL * ref.radius
    nfev = 0
    y = np.concatenate([ref.cw_to_inertial(ref.epoch, problem["thrower"]),
                        ref.cw_to_inertial(ref.epoch, problem["catcher"])])
    if t_e > ref.epoch:
        sol = integrate(y, ref.epoch, t_e, atol)
        y, nfev = sol.y[:, -1], nfev + sol.nfev
    dv_in = ref.paper_to_inertial(t_e, dv)
    thrower, catcher = y[:6].copy(), y[6:12].copy()
    payload = thrower.copy()
    payload[3:] += dv_in
    thrower[3:] -= (problem["m"] / problem["M_t"]) * dv_in

    sol = integrate(np.concatenate([thrower, catcher, payload]), t_e, t_m, atol)
    nfev += sol.nfev
    s = sol.y[:, -1].reshape(3, 6)
    miss_norm = float(np.linalg.norm(s[2, :3] - s[1, :3]))
    catcher = s[1].copy()
    catcher[3:] = (problem["M_c"] * s[1, 3:] + problem["m"] * s[2, 3:]) / (problem["M_c"] + problem["m"])
    if revs == 0:
        return miss_norm, 0.0, nfev

    T = 2.0 * math.pi / ref.omega
    n = SAMPLES_PER_REV * revs
    times = t_m + T * np.arange(n + 1) / SAMPLES_PER_REV
    sol = integrate(np.concatenate([s[0], catcher]), t_m, times[-1], atol, t_eval=times)
    nfev += sol.nfev
    rt, rc, vc = sol.y[0:3], sol.y[6:9], sol.y[9:12]          # (3, n + 1) each
    h = np.cross(rc, vc, axis=0)
    nrm = h / np.linalg.norm(h, axis=0)
    sin_part = np.einsum("ij,ij->j", np.cross(rc, rt, axis=0), nrm)
    cos_part = np.einsum("ij,ij->j", rc, rt)
    along = np.linalg.norm(rc, axis=0) * np.arctan2(sin_part, cos_part)
    tau = sol.t - t_m
    w = 2.0 * math.pi / T
    X = np.column_stack([np.ones_like(tau), tau / T, np.cos(w * tau), np.sin(w * tau),
                         np.cos(2 * w * tau), np.sin(2 * w * tau)])
    c, *_ = np.linalg.lstsq(X, along, rcond=None)
    return miss_norm, float(-c[1]), nfev


def load(scenario_path):
    sc = json.load(open(scenario_path))
    if sc.get("frame", "paper") != "paper":
        raise SystemExit("truth_baseline.py: only scenarios in the paper frame are supported")
    orb = sc["orbit"]
    ref = Reference(orb["mean_motion"], math.radians(orb["inclination_deg"]),
                    math.radians(orb.get("raan_deg", 0.0)), math.radians(orb.get("arg_latitude_deg", 0.0)),
                    sc.get("epoch", 0.0))
    problem = {"thrower": np.array(sc["thrower"]["position"] + sc["thrower"]["velocity"], float),
               "catcher": np.array(sc["catcher"]["position"] + sc["catcher"]["velocity"], float),
               "M_t": float(sc["thrower"]["mass"]), "M_c": float(sc["catcher"]["mass"]),
               "m": float(sc["payload"]["mass"])}
    if sc.get("truth", {}).get("gravity", "j2") != "j2" or sc.get("truth", {}).get("rtol", RTOL) != RTOL:
        raise SystemExit("truth_baseline.py: models two-body + J2 at rtol 1e-12 only")
    return ref, problem


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--scenario", default="configs/paper-2.1-iss.json")
    ap.add_argument("--massx", help="massx binary: take the plan from it and compare")
    ap.add_argument("--runs", type=int, default=9)
    ap.add_argument("--revs", type=int, default=10)
    ap.add_argument("--agree", type=float, default=1e-5, help="largest relative difference accepted")
    a = ap.parse_args()

    ref, problem = load(a.scenario)
    plan, lib = DEFAULT_PLAN, None
    if a.massx:
        out = subprocess.run([a.massx, "truth", a.scenario, "--plan", "drift-stop", "--revs", str(a.revs),
                              "--json"], check=True, capture_output=True, text=True).stdout
        j = json.loads(out)
        plan, lib = j["plan"], j["truth"]
    t_e, t_m, dv = float(plan["t_e"]), float(plan["t_m"]), np.array(plan["dv"], float)

    miss, drift, nfev = fly_plan(ref, problem, t_e, t_m, dv, a.revs)
    times = []
    for _ in range(a.runs):
        t0 = time.perf_counter()
        fly_plan(ref, problem, t_e, t_m, dv, a.revs)
        times.append(time.perf_counter() - t0)
    T = 2.0 * math.pi / ref.omega
    revs_flown = (t_m - ref.epoch) / T + a.revs
    print(f"plan: t_e = {t_e} s, t_m = {t_m} s, |dv| = {np.linalg.norm(dv):.10f} m/s, {a.revs} revs after the catch")
    print(f"baseline miss_norm     = {miss:.12g} m")
    print(f"baseline drift_per_rev = {drift:.12g} m/rev")
    print(f"right-hand-side evaluations: {nfev} ({nfev / revs_flown:.0f} per revolution flown, "
          f"{revs_flown:.2f} revolutions)")
    status = 0
    if lib is not None:
        dm = abs(miss - lib["miss_norm"]) / abs(lib["miss_norm"])
        dd = abs(drift - lib["drift_per_rev"]) / abs(lib["drift_per_rev"])
        print(f"massx    miss_norm     = {lib['miss_norm']:.12g} m      relative difference {dm:.1e}")
        print(f"massx    drift_per_rev = {lib['drift_per_rev']:.12g} m/rev  relative difference {dd:.1e}")
        ok = dm <= a.agree and dd <= a.agree
        print(f"AGREEMENT: {'ok' if ok else 'FAILED'} (tolerance {a.agree:g} relative)")
        status = 0 if ok else 1
    print(f"BASELINE TIMING: median = {statistics.median(times):.6f} s over {a.runs} runs "
          f"(min {min(times):.6f} s, max {max(times):.6f} s)")
    return status


if __name__ == "__main__":
    sys.exit(main())

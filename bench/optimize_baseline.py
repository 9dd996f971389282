#!/usr/bin/python3
"""numpy/scipy baseline for the optimizer benchmark (issue 16): the three paper section 3
problems (configs/paper-3.json; min-time with flight time >= 100 s, configs/paper-3.3.json)
solved the way a competent numpy/scipy script would:

  * closed-form Clohessy-Wiltshire state transition matrix, vectorised over time;
  * a vectorised N x N scan (default 2000 x 2000) over t_e in the window and tau in the
    flight-time window of the drift-stop residual Delta(u) (dv_x - dv_x*), dv_x* the closed-form
    along-track ejection velocity that stops the drift (Delta(u) = 3u sin u - 8(1 - cos u)
    removes the poles of dv_x, so its sign changes are roots);
  * every sign change along tau refined by a vectorised Illinois iteration;
  * per objective the best refined root polished by scipy SLSQP with the equality constraint
    dv_x - dv_x* = 0.

Shares no code with massx (derived from the CW equations and momentum conservation). It reads
massx's own answers (massx optimize ... --json) and exits non-zero when an objective differs by
more than 1e-5 relative, so that the benchmark compares two programs doing the same job.
Usage: bench/optimize_baseline.py --massx build/release/bin/massx [--runs 5] [--n 2000]
"""
import argparse
import json
import math
import statistics
import subprocess
import sys
import time

import numpy as np
from scipy.optimize import minimize


def load(path):
    with open(path) as f:
        s = json.load(f)
    w = s["orbit"]["mean_motion"]
    xt = np.array(s["thrower"]["position"] + s["thrower"]["velocity"], float)
    xc = np.array(s["catcher"]["position"] + s["catcher"]["velocity"], float)
    return dict(w=w, epoch=float(s.get("epoch", 0.0)), xt=xt, xc=xc,
                mt=float(s["thrower"]["mass"]), mc=float(s["catcher"]["mass"]),
                m=float(s["payload"]["mass"]), te=s["search"]["t_e"],
                tau=s["search"]["flight_time"])


def stm(w, t):
    """CW state transition matrices Phi(t), shape t.shape + (6, 6); paper frame
    (x along-track, y normal, z radial)."""
    t = np.asarray(t, float)
    s, c = np.sin(w * t), np.cos(w * t)
    P = np.zeros(t.shape + (6, 6))
    P[..., 0, 0] = 1
    P[..., 0, 2] = 6 * (s - w * t)
    P[..., 0, 3] = (4 * s - 3 * w * t) / w
    P[..., 0, 5] = -2 * (1 - c) / w
    P[..., 1, 1] = c
    P[..., 1, 4] = s / w
    P[..., 2, 2] = 4 - 3 * c
    P[..., 2, 3] = 2 * (1 - c) / w
    P[..., 2, 5] = s / w
    P[..., 3, 2] = 6 * w * (c - 1)
    P[..., 3, 3] = 4 * c - 3
    P[..., 3, 5] = -2 * s
    P[..., 4, 1] = -w * s
    P[..., 4, 4] = c
    P[..., 5, 2] = 3 * w * s
    P[..., 5, 3] = 2 * s
    P[..., 5, 5] = c
    return P


class Problem:
    def __init__(self, sc):
        self.__dict__.update(sc)
        w = self.w
        c1 = lambda x: x[3] / w + 2 * x[2]
        # C1 of the relative orbit vanishes iff dv_x = dvx_star (momentum at throw and catch)
        self.dvx_star = w * self.mt * self.mc * (c1(self.xt) - c1(self.xc)) / (
            self.m * (self.mt + self.mc + self.m))
        rel = self.xt - self.xc
        self.A0 = math.hypot(rel[5] / w, 2 * rel[3] / w + 3 * rel[2])
        self.B0 = math.hypot(rel[1], rel[4] / w)

    def throw(self, te, tau):
        """dv (..., 3), payload velocity at release, states at t_e and t_m, Delta."""
        w = self.w
        te, tau = np.broadcast_arrays(np.asarray(te, float), np.asarray(tau, float))
        Pe = stm(w, te - self.epoch)
        Xt = Pe @ self.xt
        Xc = Pe @ self.xc
        Pf = stm(w, tau)
        rc_m = np.einsum("...ij,...j->...i", Pf[..., :3, :], Xc)
        rhs = rc_m - np.einsum("...ij,...j->...i", Pf[..., :3, :3], Xt[..., :3])
        Prv = Pf[..., :3, 3:]
        # in-plane (x, z) 2x2 and out-of-plane scalar blocks of Phi_rv, solved explicitly
        a, b = Prv[..., 0, 0], Prv[..., 0, 2]
        c, d = Prv[..., 2, 0], Prv[..., 2, 2]
        det = a * d - b * c  # = -Delta / w^2
        with np.errstate(divide="ignore", invalid="ignore"):
            vx = (d * rhs[..., 0] - b * rhs[..., 2]) / det
            vz = (a * rhs[..., 2] - c * rhs[..., 0]) / det
            vy = rhs[..., 1] / Prv[..., 1, 1]
        vs = np.stack([vx, vy, vz], -1)
        dv = vs - Xt[..., 3:]
        return dict(dv=dv, vs=vs, Xt=Xt, Xc=Xc, Pf=Pf, delta=-det * w * w)

    def residual(self, te, tau):
        """Delta(u) (dv_x - dv_x*) at (t_e, tau), broadcast (m/s): the in-plane throw solved
        in closed form, Delta v_x = -w (s r_x + 2(1 - cos u) r_z) with r = Phi_rr (r_c - r_t)
        + Phi_rv v_c, all at t_e."""
        w = self.w
        te, tau = np.asarray(te, float), np.asarray(tau, float)
        th = w * (te - self.epoch)
        s0, c0 = np.sin(th), np.cos(th)
        # states at t_e from the closed-form STM rows that the residual needs
        def st(x):
            x0, z0, vx0, vz0 = x[0], x[2], x[3], x[5]
            xe = x0 + 6 * (s0 - th) * z0 + (4 * s0 - 3 * th) / w * vx0 - 2 * (1 - c0) / w * vz0
            ze = (4 - 3 * c0) * z0 + 2 * (1 - c0) / w * vx0 + s0 / w * vz0
            vxe = 6 * w * (c0 - 1) * z0 + (4 * c0 - 3) * vx0 - 2 * s0 * vz0
            vze = 3 * w * s0 * z0 + 2 * s0 * vx0 + c0 * vz0
            return xe, ze, vxe, vze
        xt, zt, vxt, _ = st(self.xt)
        xc, zc, vxc, vzc = st(self.xc)
        u = w * tau
        s, omc = np.sin(u), 1 - np.cos(u)
        drx, drz = xc - xt, zc - zt
        rx = drx + 6 * (s - u) * drz + (4 * s - 3 * u) / w * vxc - 2 * omc / w * vzc
        rz = (1 + 3 * omc) * drz + 2 * omc / w * vxc + s / w * vzc
        delta = 3 * u * s - 8 * omc
        return -w * (s * rx + 2 * omc * rz) - delta * (vxt + self.dvx_star)

    def shape_after(self, te, tau):
        """A-bar, B-bar of the relative orbit after the exchange (vectorised)."""
        w, k = self.w, self.m
        r = self.throw(te, tau)
        Xt_after = r["Xt"].copy()
        Xt_after[..., 3:] -= (self.m / self.mt) * r["dv"]
        Pf = r["Pf"]
        mv = lambda M, x: np.einsum("...ij,...j->...i", M, x)
        thr = mv(Pf, Xt_after)
        pay = mv(Pf, np.concatenate([r["Xt"][..., :3], r["vs"]], -1))
        cat = mv(Pf, r["Xc"])
        cat_after = cat.copy()
        cat_after[..., 3:] = (self.mc * cat[..., 3:] + k * pay[..., 3:]) / (self.mc + k)
        rel = thr - cat_after
        return (np.hypot(rel[..., 5] / w, 2 * rel[..., 3] / w + 3 * rel[..., 2]),
                np.hypot(rel[..., 1], rel[..., 4] / w))

    def objective(self, which, te, tau):
        if which == "closest":
            a, b = self.shape_after(te, tau)
            return (a - self.A0) ** 2 + (b - self.B0) ** 2
        if which == "min-dv":
            return (self.throw(te, tau)["dv"] ** 2).sum(-1)
        return np.asarray(tau, float)


def scan(pb, n, tau_lo):
    """Sign changes of the residual along tau on an n x n grid, refined (Illinois)."""
    te = np.linspace(pb.te[0], pb.te[1], n)
    tau = np.linspace(max(tau_lo, pb.tau[1] / n), pb.tau[1], n)
    rows, cols, fa, fb = [], [], [], []
    chunk = max(1, 250000 // n)
    for i0 in range(0, n, chunk):
        sl = slice(i0, min(i0 + chunk, n))
        g = pb.residual(te[sl, None], tau[None, :])
        ii, jj = np.nonzero(np.sign(g[:, :-1]) * np.sign(g[:, 1:]) < 0)
        rows.append(ii + i0)
        cols.append(jj)
        fa.append(g[ii, jj])
        fb.append(g[ii, jj + 1])
    rows, cols = np.concatenate(rows), np.concatenate(cols)
    a, b = tau[cols], tau[cols + 1]
    fa, fb = np.concatenate(fa), np.concatenate(fb)
    ter = te[rows]
    for _ in range(60):
        c = b - fb * (b - a) / (fb - fa)
        fc = pb.residual(ter, c)
        flip = np.sign(fc) != np.sign(fb)
        a = np.where(flip, b, a)
        fa = np.where(flip, fb, 0.5 * fa)
        b, fb = c, fc
        if np.all(np.abs(b - a) < 1e-9 * pb.tau[1]):
            break
    ok = np.isfinite(b) & (np.abs(pb.throw(ter, b)["delta"]) > 1e-8)
    return ter[ok], b[ok]


def polish(pb, which, te0, tau0, tau_lo):
    T = 2 * math.pi / pb.w
    scale = {"closest": 1.0, "min-dv": 1.0, "min-time": T}[which]
    f = lambda p: float(pb.objective(which, p[0] * T, p[1] * T)) / scale
    g = lambda p: float(pb.throw(p[0] * T, p[1] * T)["dv"][0] - pb.dvx_star)
    res = minimize(f, np.array([te0 / T, tau0 / T]), method="SLSQP",
                   bounds=[(pb.te[0] / T, pb.te[1] / T), (tau_lo / T, pb.tau[1] / T)],
                   constraints=[dict(type="eq", fun=g)],
                   options=dict(ftol=1e-14, maxiter=200))
    return res.x[0] * T, res.x[1] * T


def solve_all(pb, tau_lo_min_time, n):
    """One scan of the window, then the best root of each objective polished."""
    te, tau = scan(pb, n, pb.tau[0])
    out = {}
    for which in ("closest", "min-dv", "min-time"):
        vals = pb.objective(which, te, tau)
        tau_lo = pb.tau[0]
        if which == "min-time":
            tau_lo = tau_lo_min_time
            vals = np.where(tau >= tau_lo, vals, np.inf)
        j = int(np.argmin(vals))
        t1, t2 = polish(pb, which, te[j], tau[j], tau_lo)
        out[which] = (t1, t2, float(pb.objective(which, t1, t2)))
    return out


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--massx", required=True)
    ap.add_argument("--runs", type=int, default=5)
    ap.add_argument("--n", type=int, default=2000)
    args = ap.parse_args()
    # paper-3.3 is paper-3 with flight times >= 100 s: one scan serves the three problems
    p3, p33 = Problem(load("configs/paper-3.json")), load("configs/paper-3.3.json")
    assert p33["te"] == p3.te and p33["tau"][1] == p3.tau[1]
    times, res = [], None
    for _ in range(args.runs):
        t0 = time.perf_counter()
        res = solve_all(p3, p33["tau"][0], args.n)
        times.append(time.perf_counter() - t0)
    bad = False
    print("AGREEMENT (objective at the optimum: baseline vs massx optimize --json)")
    for which, cfg in [("closest", "configs/paper-3.json"), ("min-dv", "configs/paper-3.json"),
                       ("min-time", "configs/paper-3.3.json")]:
        j = json.loads(subprocess.run([args.massx, "optimize", which, cfg, "--json"], check=True,
                                      capture_output=True, text=True).stdout)
        best = j["best"]
        mine = res[which][2]
        theirs = best["value"]
        rel = abs(mine - theirs) / max(abs(theirs), 1e-12)
        print(f"  {which:9s} baseline t_e = {res[which][0]:.4f} s, tau = {res[which][1]:.4f} s, "
              f"value = {mine:.9g}; massx value = {theirs:.9g}; relative difference {rel:.1e}")
        bad |= not rel <= 1e-5
    print(f"BASELINE TIMING ({args.n} x {args.n} scan + Illinois + SLSQP, the three problems): "
          f"runs = {', '.join(f'{t:.3f}' for t in times)} s; median = {statistics.median(times):.4f} s")
    sys.exit(1 if bad else 0)


if __name__ == "__main__":
    main()

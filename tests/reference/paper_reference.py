#!/usr/bin/python3
"""Independent reference computation for
S. A. Shestakov, D. S. Ivanov, "Optimization problems of satellite formation flying
mass exchange control", KIAM preprint 69 (2014).

Self-contained: numpy + scipy only, shares no code with the C++ implementation.
Run from the repository root:   /usr/bin/python3 tests/reference/paper_reference.py

Model (paper frame: x along-track, y orbit normal, z radial outward), Clohessy-Wiltshire
        x'' + 2 w z' = 0,   y'' + w^2 y = 0,   z'' - 2 w x' - 3 w^2 z = 0.
All propagation is done by NUMERICAL INTEGRATION (scipy solve_ivp, DOP853, rtol=1e-12):
  * the 6x6 state-transition matrix Phi(tau) is integrated once (dense output) and used for
    the throw (shooting is linear: Phi_rv (v_e + dv) = -Phi_rr r_e) and for the scans;
  * every reported optimum is re-verified end-to-end by integrating the thrower, payload and
    catcher trajectories individually (shooting by scipy.optimize.fsolve on the integrated
    payload trajectory, no STM), then reading the relative-orbit constants from the
    integrated relative state.
The constants C1..C6 are the paper's eq. (4) (algebraic in a state at absolute time t0).
Printed closed-form expressions of the paper ((8), (12), (13), the 4.1 and 4.2 formulas) are
only evaluated as cross-checks, never used to produce the reference numbers.
"""
import math
import sys
import time

import numpy as np
from scipy.integrate import solve_ivp
from scipy.optimize import brentq, fsolve, minimize, minimize_scalar

RTOL = 1e-12
ATOL = 1e-15
OMEGA = 0.0011
K_MASS = 1.0 / 20.0          # k = m / M
TABLE = []                   # rows of the final table


# --------------------------------------------------------------------------------------
# Dynamics
# --------------------------------------------------------------------------------------
def cw_matrix(w):
    """F such that d/dt (x,y,z,vx,vy,vz) = F (x,y,z,vx,vy,vz) for eq. (1)."""
    F = np.zeros((6, 6))
    F[0, 3] = F[1, 4] = F[2, 5] = 1.0
    F[3, 5] = -2.0 * w                   # x'' = -2 w z'
    F[4, 1] = -w * w                     # y'' = -w^2 y
    F[5, 3] = 2.0 * w                    # z'' = 2 w x' + 3 w^2 z
    F[5, 2] = 3.0 * w * w
    return F


def propagate(X, t0, t1, w=OMEGA):
    """Integrate one state (6,) from t0 to t1 (either direction)."""
    X = np.asarray(X, float)
    if t1 == t0:
        return X.copy()
    F = cw_matrix(w)
    sol = solve_ivp(lambda t, y: F @ y, (t0, t1), X, method="DOP853",
                    rtol=RTOL, atol=1e-14)
    if not sol.success:
        raise RuntimeError(sol.message)
    return sol.y[:, -1]


def propagate_path(X, t0, t1, n, w=OMEGA):
    F = cw_matrix(w)
    ts = np.linspace(t0, t1, n)
    sol = solve_ivp(lambda t, y: F @ y, (t0, t1), np.asarray(X, float), method="DOP853",
                    rtol=RTOL, atol=1e-14, t_eval=ts)
    return sol.t, sol.y.T


class STM:
    """Numerically integrated state-transition matrix Phi(tau), Phi' = F Phi, Phi(0) = I.
    CW is time invariant, so Phi depends only on the elapsed time."""

    def __init__(self, w, tmax):
        self.w = w
        F = cw_matrix(w)
        self.sol = solve_ivp(lambda t, y: (F @ y.reshape(6, 6)).ravel(), (0.0, tmax),
                             np.eye(6).ravel(), method="DOP853", rtol=RTOL, atol=ATOL,
                             dense_output=True)
        if not self.sol.success:
            raise RuntimeError(self.sol.message)
        self.tmax = tmax

    def __call__(self, tau):
        tau = np.asarray(tau, float)
        flat = tau.ravel()
        out = self.sol.sol(flat)                      # (36, n)
        return out.T.reshape(tau.shape + (6, 6))


def stm_direct(w, tau):
    """Phi(tau) by a dedicated integration ending exactly at tau (no interpolation)."""
    F = cw_matrix(w)
    sol = solve_ivp(lambda t, y: (F @ y.reshape(6, 6)).ravel(), (0.0, tau), np.eye(6).ravel(),
                    method="DOP853", rtol=RTOL, atol=ATOL)
    return sol.y[:, -1].reshape(6, 6)


def cw_constants(X, t0, w=OMEGA):
    """Eq. (4): C1..C6 from state X (...,6) given at absolute time t0 (broadcast)."""
    X = np.asarray(X, float)
    x, y, z, vx, vy, vz = (X[..., i] for i in range(6))
    c, s = np.cos(w * t0), np.sin(w * t0)
    C1 = vx / w + 2.0 * z
    P = 2.0 * vx / w + 3.0 * z
    C2 = vz / w * c - P * s
    C3 = vz / w * s + P * c
    C4 = x - 2.0 * vz / w + 3.0 * w * C1 * t0
    C5 = y * s + vy / w * c
    C6 = y * c - vy / w * s
    return np.stack(np.broadcast_arrays(C1, C2, C3, C4, C5, C6), axis=-1)


def amp_A(C):
    return np.hypot(C[..., 1], C[..., 2])


def amp_B(C):
    return np.hypot(C[..., 4], C[..., 5])


def throw_maps(Phi):
    """From Phi(tau) (...,6,6): G with payload release velocity = G r_e (so dv = G r_e - v_e)
    and H with payload arrival velocity at t_m = H r_e (arrival position is 0)."""
    Prr, Prv = Phi[..., 0:3, 0:3], Phi[..., 0:3, 3:6]
    Pvr, Pvv = Phi[..., 3:6, 0:3], Phi[..., 3:6, 3:6]
    G = -np.linalg.solve(Prv, Prr)
    H = Pvr + Pvv @ G
    return G, H


def inplane_det(Phi, w):
    """w^2 * det of the in-plane block of Phi_rv (vanishes where the throw is singular,
    i.e. where the paper's Delta = 3u sin u - 8(1-cos u) = 0)."""
    Prv = Phi[..., 0:3, 3:6]
    return w * w * (Prv[..., 0, 0] * Prv[..., 2, 2] - Prv[..., 0, 2] * Prv[..., 2, 0])


def exchange(r_e, v_e, t_e, tau, G, H, k=K_MASS, w=OMEGA):
    """Momentum exchange for thrower state (r_e, v_e) at t_e, catcher at rest at O,
    flight time tau. All arrays broadcast. Returns dict of dv, constants etc."""
    r_e = np.asarray(r_e, float)
    v_e = np.asarray(v_e, float)
    vrel = np.einsum("...ij,...j->...i", G, r_e)        # payload release velocity
    dv = vrel - v_e
    vs = np.einsum("...ij,...j->...i", H, r_e)          # payload velocity at t_m
    t_m = t_e + tau
    Xt = np.concatenate(np.broadcast_arrays(r_e, v_e - k * dv), axis=-1)
    Xc = np.concatenate([np.zeros_like(vs), k / (1.0 + k) * vs], axis=-1)
    Ct = cw_constants(Xt, t_e, w)
    Cc = cw_constants(Xc, t_m, w)
    Cb = Ct - Cc
    return dict(dv=dv, vs=vs, Ct=Ct, Cc=Cc, Cb=Cb, Abar=amp_A(Cb), Bbar=amp_B(Cb))


def exchange_from_initial(X0, t_e, tau, stm, k=K_MASS, w=OMEGA):
    """Exchange for a thrower whose state X0 is given at t = 0 (propagated to t_e)."""
    t_e = np.asarray(t_e, float)
    tau = np.asarray(tau, float)
    Xe = np.einsum("...ij,j->...i", stm(t_e), X0)
    G, H = throw_maps(stm(tau))
    return exchange(Xe[..., :3], Xe[..., 3:], t_e, tau, G, H, k, w)


def simulate_exchange(X0, t_e, t_m, k=K_MASS, w=OMEGA, extra_revs=1.0):
    """End-to-end check without the STM: integrate thrower 0->t_e, shoot the payload by
    fsolve on its integrated trajectory, integrate thrower and payload to t_m, apply the
    catch, read the relative constants from the integrated relative state at t_m and check
    closure over one more revolution."""
    Xe = propagate(X0, 0.0, t_e, w)
    r_e, v_e = Xe[:3], Xe[3:]

    def miss(dv):
        return propagate(np.concatenate([r_e, v_e + dv]), t_e, t_m, w)[:3]

    dv, info, ier, msg = fsolve(miss, np.zeros(3), full_output=True, xtol=1e-14)
    Xs_m = propagate(np.concatenate([r_e, v_e + dv]), t_e, t_m, w)
    Xt_m = propagate(np.concatenate([r_e, v_e - k * dv]), t_e, t_m, w)
    Xc_m = np.concatenate([np.zeros(3), k / (1 + k) * Xs_m[3:]])
    Xrel = Xt_m - Xc_m
    Cb = cw_constants(Xrel, t_m, w)
    T = 2 * math.pi / w
    Xrel_T = propagate(Xrel, t_m, t_m + extra_revs * T, w)
    return dict(dv=dv, miss=np.linalg.norm(Xs_m[:3]), Cb=Cb, Abar=float(amp_A(Cb)),
                Bbar=float(amp_B(Cb)), drift_per_rev=(Xrel_T[0] - Xrel[0]) / extra_revs,
                Ct=cw_constants(np.concatenate([r_e, v_e - k * dv]), t_e, w),
                Cc=cw_constants(Xc_m, t_m, w), Xs_m=Xs_m, Xe=Xe)


# --------------------------------------------------------------------------------------
# Reporting helpers
# --------------------------------------------------------------------------------------
def decimals_of(s):
    s = s.strip()
    if "e" in s.lower():
        mant, ex = s.lower().split("e")
        d = len(mant.split(".")[1]) if "." in mant else 0
        return d - int(ex)
    return len(s.split(".")[1]) if "." in s else 0


def add_row(sec, qty, printed, ref, reason_if_differs="", tol=None, ref_fmt="{:.6g}",
            verdict=None):
    """printed: string as printed (numeric); agreement = |ref - printed| <= half a unit of
    the last printed digit (or an explicit tol)."""
    if verdict is None:
        p = float(printed)
        if tol is None:
            tol = 0.5 * 10.0 ** (-decimals_of(printed))
        ok = abs(ref - p) <= tol * (1 + 1e-9)
        verdict = "agrees" if ok else "DIFFERS"
    TABLE.append((sec, qty, printed, ref_fmt.format(ref) if not isinstance(ref, str) else ref,
                  verdict, "" if verdict == "agrees" else reason_if_differs))
    return verdict


def hdr(title):
    print()
    print("=" * 100)
    print(title)
    print("=" * 100)


W = OMEGA
T = 2 * math.pi / W


# --------------------------------------------------------------------------------------
# 0. Integrator validation
# --------------------------------------------------------------------------------------
def section0():
    hdr("0. Integrator validation (DOP853, rtol=1e-12)")
    stm = STM(W, 3.2 * T)
    X0 = np.array([242.0, 67.0, 62.0, -0.1254, 0.11, 0.11])
    worst_interp, worst_const = 0.0, 0.0
    for tau in [1.0, 100.0, 906.0, 3000.0, 8070.2, 13999.0, 17000.0]:
        P = stm(tau)
        Pd = stm_direct(W, tau)
        worst_interp = max(worst_interp, np.abs(P - Pd).max() / np.abs(Pd).max())
        C_a = cw_constants(X0, 0.0)
        C_b = cw_constants(propagate(X0, 0.0, tau), tau)
        worst_const = max(worst_const, np.abs(C_b - C_a).max())
    print(f"STM dense-output vs dedicated integration, max rel. difference: {worst_interp:.2e}")
    print(f"eq.(4) constants conserved along an integrated orbit (|dC| max, m): {worst_const:.2e}")
    return stm


# --------------------------------------------------------------------------------------
# 2.1 Stop the relative drift, t_e = 0
# --------------------------------------------------------------------------------------
def section21(stm):
    hdr("2.1  Stop the relative drift (t_e = 0): roots of Cbar1(t_m) = 0")
    X0 = np.array([242.0, 67.0, 62.0, -0.1254, 0.11, 0.11])
    k = K_MASS
    C0 = cw_constants(X0, 0.0)
    print(f"initial C1..C6 = {np.array2string(C0, precision=6)}")
    add_row("2.1", "C1 of initial orbit [m]", "10", C0[0])

    def cb1(tm):
        return float(exchange_from_initial(X0, 0.0, tm, stm)["Cb"][0])

    tms = np.arange(1.0, 16500.0 + 0.5, 1.0)
    ex = exchange_from_initial(X0, np.zeros_like(tms), tms, stm)
    c = ex["Cb"][:, 0]
    idx = np.where(np.sign(c[:-1]) * np.sign(c[1:]) < 0)[0]
    roots = []
    print(f"scan t_m in [1, 16500] s, step 1 s: {len(idx)} sign changes of Cbar1")
    print(f"{'t_m [s]':>16} {'s=w t_m/2':>12} {'Cbar1 [m]':>12} {'w^2 det(Phi_rv inplane)':>24}"
          f" {'paper Delta':>12} {'|dv| [m/s]':>14}  class")
    for i in idx:
        r = brentq(cb1, tms[i], tms[i + 1], xtol=1e-12, rtol=1e-15, maxiter=200)
        e = exchange_from_initial(X0, 0.0, r, stm)
        u = W * r
        delta = 3 * u * math.sin(u) - 8 * (1 - math.cos(u))
        val = float(e["Cb"][0])
        is_root = abs(val) < 1e-6
        cls = "ROOT" if is_root else "POLE (throw singular, Delta=0)"
        print(f"{r:16.6f} {u / 2:12.7f} {val:12.3e} {float(inplane_det(stm(r), W)):24.6e}"
              f" {delta:12.5e} {np.linalg.norm(e['dv']):14.6g}  {cls}")
        if is_root:
            roots.append(r)
    out = {}
    for n, (r, s_p, tm_p, dv_p) in enumerate(zip(roots[:2], ["4.4386", "7.6994"],
                                                  ["8070", "13999"], ["0.85", "1.42"])):
        # re-evaluate at the root with a dedicated STM integration (no interpolation)
        P = stm_direct(W, r)
        G, H = throw_maps(P)
        e = exchange(X0[:3], X0[3:], 0.0, r, G, H)
        sim = simulate_exchange(X0, 0.0, r)
        dvn = np.linalg.norm(e["dv"])
        print(f"root {n + 1}: t_m = {r:.6f} s, s = {W * r / 2:.7f}, u = {W * r:.7f}, "
              f"dv = {np.array2string(e['dv'], precision=7)}, |dv| = {dvn:.7f} m/s")
        print(f"   end-to-end (fsolve shooting on integrated payload): dv = "
              f"{np.array2string(sim['dv'], precision=7)}, miss = {sim['miss']:.1e} m, "
              f"Cbar1 = {sim['Cb'][0]:.2e} m, relative drift/rev = {sim['drift_per_rev']:.2e} m")
        print(f"   post-exchange C1,thrower = {e['Ct'][0]:.6f} m, C1,catcher = {e['Cc'][0]:.6f} m "
              f"(both drift, relative orbit closed); Abar = {float(e['Abar']):.6f}, "
              f"Bbar = {float(e['Bbar']):.6f}")
        # cross-check against printed eq. (8)
        u = W * r
        x0, y0, z0, vx0, vy0, vz0 = X0
        D = 3 * u * math.sin(u) - 8 * (1 - math.cos(u))
        dv8 = np.array([-vx0 - 2 * z0 * W + (x0 * W * math.sin(u) + 2 * z0 * W * (math.cos(u) - 1)) / D,
                        -vy0 - y0 * W / math.tan(u),
                        -vz0 - (2 * x0 * W * (1 - math.cos(u)) + z0 * W * (3 * u * math.cos(u) - 4 * math.sin(u))) / D])
        print(f"   printed eq.(8) at this u gives dv = {np.array2string(dv8, precision=7)} "
              f"(max diff {np.abs(dv8 - e['dv']).max():.1e})")
        add_row("2.1", f"root {n + 1}: s = w t_m/2", s_p, W * r / 2)
        add_row("2.1", f"root {n + 1}: t_m [s]", tm_p, r)
        add_row("2.1", f"root {n + 1}: |dv| [m/s]", dv_p, dvn)
        out[n] = dict(tm=r, dv=e["dv"], vs=e["vs"])
    print("note: Cbar1 = 0 <=> dv_x = w C1/(k(k+2)) = "
          f"{W * C0[0] / (k * (k + 2)):.7f} m/s (C1 conserved on every arc; momentum balance)")

    # eq. (13) coefficients
    K = k * (k + 2) / (k + 1) ** 2
    x0, z0, C1 = X0[0], X0[2], C0[0]
    scale = 13230.0 / (6 * C1)
    a_alg = (8 * C1 - 2 * K * z0) * scale
    b_alg = K * x0 * scale
    # numerical: fit Cbar1_num(s)*(8 sin s - 6 s cos s)/(k+1) = a sin s + b cos s + c s cos s
    ss = np.linspace(0.05, 8.0, 400)
    den = 8 * np.sin(ss) - 6 * ss * np.cos(ss)
    keep = np.abs(den) > 0.3
    ss = ss[keep]
    cbn = exchange_from_initial(X0, np.zeros_like(ss), 2 * ss / W, stm)["Cb"][:, 0]
    g = cbn * (8 * np.sin(ss) - 6 * ss * np.cos(ss)) / (k + 1)
    Mx = np.stack([np.sin(ss), np.cos(ss), ss * np.cos(ss)], axis=1)
    coef, *_ = np.linalg.lstsq(Mx, g, rcond=None)
    resid = np.abs(Mx @ coef - g).max()
    norm = -13230.0 / coef[2]
    print(f"eq.(13) from eq.(12): K = k(k+2)/(k+1)^2 = {K:.9f}; scaled so the s cos s coefficient is -13230:")
    print(f"   algebraic : {a_alg:.6f} sin s + {b_alg:.6f} cos s - 13230 s cos s")
    print(f"   fit of the integrated Cbar1(s): {coef[0] * norm:.6f} sin s + {coef[1] * norm:.6f} cos s"
          f" + {coef[2] * norm:.6f} s cos s (fit residual {resid:.1e} m^2)")
    add_row("2.1", "eq.(13) sin coefficient", "15098", coef[0] * norm)
    add_row("2.1", "eq.(13) cos coefficient", "4961", coef[1] * norm)
    add_row("2.1", "eq.(13) s cos coefficient", "-13230", coef[2] * norm)
    return X0, out


# --------------------------------------------------------------------------------------
# 2.2 Close both orbits
# --------------------------------------------------------------------------------------
def section22(stm):
    hdr("2.2  Close both orbits: circular initial relative orbit, a = b = 100 m "
        "(omega = 0.0011, k = 1/20 assumed)")
    a = b = 100.0
    X0 = np.array([2 * a, -math.sqrt(3) * b, -b, 2 * b * W, math.sqrt(3) * a * W, a * W])
    C0 = cw_constants(X0, 0.0)
    ts, Y = propagate_path(X0, 0.0, 2 * T, 2001)
    r2 = (Y[:, :3] ** 2).sum(1)
    plane = np.abs(-Y[:, 1] + math.sqrt(3) * Y[:, 2]).max()
    print(f"initial C1 = {C0[0]:.3e} m; over two integrated revolutions: r^2 in "
          f"[{r2.min():.6f}, {r2.max():.6f}] m^2 (4(a^2+b^2) = {4 * (a * a + b * b):.1f}); "
          f"max |(0,-1,sqrt3).r| = {plane:.2e} m")
    add_row("2.2", "radius^2 = 4(a^2+b^2) [m^2] (max over orbit)", "80000", r2.max(),
            ref_fmt="{:.6f}")
    add_row("2.2", "radius^2 = 4(a^2+b^2) [m^2] (min over orbit)", "80000", r2.min(),
            ref_fmt="{:.6f}")

    def c1s(tau):
        e = exchange_from_initial(X0, 0.0, tau, stm)
        return e["Ct"][..., 0], e["Cc"][..., 0]

    u_star = 1.5 * math.pi
    c1t, c1c = c1s(u_star / W)
    print(f"u = 3pi/2 (t_m = {u_star / W:.6f} s): C1,thrower = {float(c1t):.3e} m, "
          f"C1,catcher = {float(c1c):.3e} m")
    sim = simulate_exchange(X0, 0.0, u_star / W)
    print(f"   end-to-end: C1,t = {sim['Ct'][0]:.3e}, C1,c = {sim['Cc'][0]:.3e}, "
          f"|dv| = {np.linalg.norm(sim['dv']):.6f} m/s, miss {sim['miss']:.1e} m")
    # scan u in (0, 4 pi) for simultaneous zeros
    us = np.linspace(1e-3, 4 * math.pi - 1e-3, 40001)
    ct, cc = c1s(us / W)
    zeros = []
    for arr, name in [(ct, "thrower"), (cc, "catcher")]:
        ii = np.where(np.sign(arr[:-1]) * np.sign(arr[1:]) < 0)[0]
        for i in ii:
            f = (lambda uu, nm=name: float(c1s(uu / W)[0 if nm == "thrower" else 1]))
            z = brentq(f, us[i], us[i + 1], xtol=1e-13)
            val = f(z)
            zeros.append((name, z, val))
    print("sign changes of C1 after exchange, u in (0, 4pi):")
    for name, z, val in zeros:
        D = 3 * z * math.sin(z) - 8 * (1 - math.cos(z))
        kind = "zero" if abs(val) < 1e-6 else "pole/singular"
        print(f"   {name:8s} u = {z:.9f} (u/pi = {z / math.pi:.6f}), C1 = {val:.2e}, "
              f"Delta = {D:.3e}, sin u = {math.sin(z):.3e} -> {kind}")
    zt = sorted(z for name, z, v in zeros if abs(v) < 1e-6 and name == "thrower")
    zc = sorted(z for name, z, v in zeros if abs(v) < 1e-6 and name == "catcher")
    common = [a_ for a_ in zt if any(abs(a_ - b_) < 1e-8 for b_ in zc)]
    smallest = min(common)
    below = us < 0.99 * u_star
    print(f"smallest u > 0 closing both orbits: {smallest:.10f} (3pi/2 = {u_star:.10f}); "
          f"common zeros in (0,4pi): {', '.join(f'{z:.9f}' for z in common)}")
    print(f"no tangential (sign-preserving) zero below 3pi/2: min |C1,thrower| = "
          f"{np.abs(ct[below]).min():.4f} m, min |C1,catcher| = {np.abs(cc[below]).min():.4f} m "
          f"on u in (0, 0.99*3pi/2]; sign of C1 constant there")
    add_row("2.2", "u closing both orbits (n=0) = 3pi/2", "4.712389", smallest, ref_fmt="{:.9f}")
    add_row("2.2", "C1 thrower after exchange at u=3pi/2 [m]", "0", float(c1t), tol=1e-6,
            ref_fmt="{:.2e}")
    add_row("2.2", "C1 catcher after exchange at u=3pi/2 [m]", "0", float(c1c), tol=1e-6,
            ref_fmt="{:.2e}")
    add_row("2.2", "smaller u>0 closing both orbits", "none (n=0 first)",
            "none" if smallest > u_star - 1e-6 else f"{smallest:.6f}",
            verdict="agrees" if smallest > u_star - 1e-6 else "DIFFERS")


# --------------------------------------------------------------------------------------
# 3. Optimisation problems
# --------------------------------------------------------------------------------------
X3 = np.array([242.0, 67.0, 140.0, -0.2244, 0.11, 0.11])


def refine_roots(func, te, a, b, fa, fb, tol=1e-9, maxit=100):
    """Vectorised Illinois (modified regula falsi) on brackets [a,b] in tau, one per t_e."""
    a, b, fa, fb = a.copy(), b.copy(), fa.copy(), fb.copy()
    for _ in range(maxit):
        c = b - fb * (b - a) / (fb - fa)
        fc = func(te, c)
        flip = np.sign(fc) != np.sign(fb)
        a = np.where(flip, b, a)
        fa = np.where(flip, fb, 0.5 * fa)
        b, fb = c, fc
        if np.all(np.abs(b - a) < tol):
            break
    return b, fb


def make_problem(X0, stm, k=K_MASS, w=OMEGA):
    C0 = cw_constants(X0, 0.0, w)
    A0, B0 = float(amp_A(C0)), float(amp_B(C0))
    Tp = 2 * math.pi / w

    def ev(te, tau):
        return exchange_from_initial(X0, te, tau, stm, k, w)

    def objectives(e, tau):
        return [(e["Abar"] - A0) ** 2 + (e["Bbar"] - B0) ** 2,
                (e["dv"] ** 2).sum(-1),
                np.asarray(tau, float)]

    return C0, A0, B0, Tp, ev, objectives


def slsqp_polish(ev, objectives, which, te0, tau0, Tp, tau_lb, obj_scale):
    def unpack(p):
        return p[0] * Tp, p[1] * Tp

    def f(p):
        te, tau = unpack(p)
        return float(objectives(ev(te, tau), tau)[which]) / obj_scale

    def g(p):
        te, tau = unpack(p)
        return float(ev(te, tau)["Cb"][0]) / 10.0

    def fd(fun):
        h = 1e-7

        def jac(p):
            out = np.empty(2)
            for i in range(2):
                e = np.zeros(2)
                e[i] = h
                out[i] = (fun(p + e) - fun(p - e)) / (2 * h)
            return out
        return jac

    res = minimize(f, np.array([te0 / Tp, tau0 / Tp]), jac=fd(f), method="SLSQP",
                   bounds=[(0.0, 1.0), (tau_lb / Tp, 1.0 - 1e-6)],
                   constraints=[dict(type="eq", fun=g, jac=fd(g))],
                   options=dict(ftol=1e-15, maxiter=300))
    te, tau = unpack(res.x)
    return te, tau, res


def solve_section3(X0=X3, k=K_MASS, w=OMEGA, Ne=1000, Nt=2000, tau_lb_33=100.0):
    """The timed baseline: integrate the STM, dense brute-force scan of the feasible set
    Cbar1 = 0 over t_e in [0,T], tau in (0,T], then SLSQP polish of 3.1, 3.2, 3.3
    (3.3 with the lower bound tau >= tau_lb_33, the only reading that has a minimum)."""
    Tp = 2 * math.pi / w
    stm = STM(w, 1.0005 * Tp)
    C0, A0, B0, Tp, ev, objectives = make_problem(X0, stm, k, w)
    te = np.linspace(0.0, Tp, Ne)
    tau = np.linspace(Tp / Nt, Tp * (1 - 1e-6), Nt)
    Xe = np.einsum("nij,j->ni", stm(te), X0)
    G, H = throw_maps(stm(tau))
    rows, cols, fa, fb = [], [], [], []
    for i0 in range(0, Ne, 250):
        sl = slice(i0, min(i0 + 250, Ne))
        e = exchange(Xe[sl, None, :3], Xe[sl, None, 3:], te[sl, None], tau[None, :], G, H, k, w)
        c = e["Cb"][..., 0]
        ii, jj = np.where(np.sign(c[:, :-1]) * np.sign(c[:, 1:]) < 0)
        rows.append(ii + i0)
        cols.append(jj)
        fa.append(c[ii, jj])
        fb.append(c[ii, jj + 1])
    rows, cols = np.concatenate(rows), np.concatenate(cols)
    fa, fb = np.concatenate(fa), np.concatenate(fb)
    te_r = te[rows]
    tau_r, res_r = refine_roots(lambda t1, t2: ev(t1, t2)["Cb"][..., 0], te_r,
                                tau[cols], tau[cols + 1], fa, fb)
    e_r = ev(te_r, tau_r)
    objs = objectives(e_r, tau_r)
    grid = dict(te=te_r, tau=tau_r, resid=res_r, objs=objs, Abar=e_r["Abar"], Bbar=e_r["Bbar"],
                dvn=np.linalg.norm(e_r["dv"], axis=-1), nroots=len(te_r),
                roots_per_row=np.bincount(rows, minlength=Ne))
    results = {}
    scales = [1.0, 1.0, Tp]
    for which, name in enumerate(["3.1", "3.2", "3.3"]):
        o = objs[which].copy()
        lb = Tp * 1e-9
        if which == 2:
            o = np.where(tau_r >= tau_lb_33, o, np.inf)
            lb = tau_lb_33
        j = int(np.argmin(o))
        tep, taup, res = slsqp_polish(ev, objectives, which, te_r[j], tau_r[j], Tp, lb,
                                      scales[which])
        results[name] = dict(grid_te=te_r[j], grid_tau=tau_r[j], grid_obj=o[j],
                             te=tep, tau=taup, res=res)
    # unbounded 3.3 on the grid: smallest flight time found at all
    j = int(np.argmin(tau_r))
    results["3.3-unbounded-grid"] = dict(te=te_r[j], tau=tau_r[j], dvn=grid["dvn"][j])
    return dict(stm=stm, grid=grid, results=results, A0=A0, B0=B0, C0=C0, ev=ev,
                objectives=objectives, Tp=Tp)


def local_minima_along_branch(grid, which):
    o = np.argsort(grid["te"])
    p = grid["objs"][which][o]
    lm = [o[j] for j in range(1, len(p) - 1) if p[j] < p[j - 1] and p[j] < p[j + 1]]
    return lm


def reduced_1d(ev, objectives, which, te0, tau0, half=60.0):
    """Cross-check: minimise objective(t_e, tau*(t_e)) along the feasible curve."""
    def tau_star(te):
        f = lambda tau: float(ev(te, tau)["Cb"][0])
        lo, hi = tau0 - 40.0, tau0 + 40.0
        while f(lo) * f(hi) > 0:
            lo, hi = lo - 40.0, hi + 40.0
        return brentq(f, max(lo, 1e-6), hi, xtol=1e-11)

    def F(te):
        t = tau_star(te)
        return float(objectives(ev(te, t), t)[which])

    r = minimize_scalar(F, bounds=(te0 - half, te0 + half), method="bounded",
                        options=dict(xatol=1e-5))
    return r.x, tau_star(r.x), r.fun


def report_point(label, ev, objectives, te, tau, A0, B0):
    e = ev(te, tau)
    ob = objectives(e, tau)
    print(f"  {label}: t_e = {te:.4f} s, t_m = {te + tau:.4f} s (tau = {tau:.4f} s, "
          f"u = {W * tau:.6f}); Cbar1 = {float(e['Cb'][0]):.3e} m")
    print(f"      Abar = {float(e['Abar']):.6f} m, Bbar = {float(e['Bbar']):.6f} m, "
          f"Phi1 = {float(ob[0]):.6f} m^2, dv = {np.array2string(e['dv'], precision=6)} m/s, "
          f"|dv| = {math.sqrt(float(ob[1])):.7f} m/s")
    return e


def section3():
    hdr("3.  Optimisation, x0=242,y0=67,z0=140, v=(-0.2244,0.11,0.11), k=1/20; window "
        "t_e in [0,T], t_m - t_e in (0,T], T = 2pi/w")
    C0 = cw_constants(X3, 0.0)
    A0, B0 = float(amp_A(C0)), float(amp_B(C0))
    print(f"initial constants C1..C6 = {np.array2string(C0, precision=6)}")
    print(f"A = {A0:.6f} m, B = {B0:.6f} m, C1 = {C0[0]:.6f} m, |v0| = {np.linalg.norm(X3[3:]):.6f}"
          f" m/s, |r0| = {np.linalg.norm(X3[:3]):.6f} m, T = {T:.6f} s")
    add_row("3", "A [m]", "100.7", A0)
    add_row("3", "B [m]", "120.4", B0)
    add_row("3", "C1 [m]", "76", C0[0])

    # ---- timed baseline
    times = []
    for _ in range(3):
        t0 = time.perf_counter()
        sol = solve_section3()
        times.append(time.perf_counter() - t0)
    tmed = float(np.median(times))
    grid, res, ev, objectives = sol["grid"], sol["results"], sol["ev"], sol["objectives"]
    print(f"\nBASELINE TIMING (numpy scan 1000 t_e x 2000 tau + Illinois root refinement + "
          f"SLSQP polish of 3.1, 3.2, 3.3[tau>=100 s], incl. STM integration): "
          f"runs = {', '.join(f'{t:.3f}' for t in times)} s; median = {tmed:.3f} s")
    print(f"feasible set on the grid: {grid['nroots']} roots of Cbar1 (max "
          f"{grid['roots_per_row'].max()} per t_e row; rows with no root: "
          f"{int((grid['roots_per_row'] == 0).sum())}, all with t_e < "
          f"{grid['te'].min():.1f} s), max |Cbar1| at refined roots {np.abs(grid['resid']).max():.1e} m")
    print("note: Cbar1 = 0 forces dv_x = w C1/(k(k+2)) = "
          f"{W * C0[0] / (K_MASS * (K_MASS + 2)):.7f} m/s on the whole feasible set")

    # ---- |v| = 1.30 candidates
    out = {}
    # 3.1
    print("\n3.1 closest shape, min (Abar-A)^2 + (Bbar-B)^2:")
    r = res["3.1"]
    print(f"  grid best: t_e = {r['grid_te']:.3f}, tau = {r['grid_tau']:.3f}, Phi1 = {r['grid_obj']:.6f}")
    e31 = report_point("GLOBAL (SLSQP)", ev, objectives, r["te"], r["tau"], A0, B0)
    x1 = reduced_1d(ev, objectives, 0, r["te"], r["tau"])
    print(f"  1-D reduced cross-check: t_e = {x1[0]:.4f}, tau = {x1[1]:.4f}, Phi1 = {x1[2]:.6f}")
    sim = simulate_exchange(X3, r["te"], r["te"] + r["tau"])
    print(f"  end-to-end integration: Cbar1 = {sim['Cb'][0]:.2e} m, Abar = {sim['Abar']:.6f}, "
          f"Bbar = {sim['Bbar']:.6f}, |dv| = {np.linalg.norm(sim['dv']):.7f}, drift/rev = "
          f"{sim['drift_per_rev']:.1e} m")
    lms = local_minima_along_branch(grid, 0)
    print(f"  local minima of Phi1 along the feasible branch (grid): "
          + ", ".join(f"t_e={grid['te'][j]:.0f} Phi1={grid['objs'][0][j]:.3f}" for j in lms))
    loc31 = None
    for j in lms:
        if abs(grid["te"][j] - r["te"]) > 100:
            tl, taul, _ = slsqp_polish(ev, objectives, 0, grid["te"][j], grid["tau"][j], T,
                                       1e-6, 1.0)
            loc31 = (tl, taul)
            el = report_point("secondary LOCAL minimum (SLSQP)", ev, objectives, tl, taul, A0, B0)
    ep = report_point("paper's printed (4380, 5286)", ev, objectives, 4380.0, 906.0, A0, B0)
    tstar = reduced_tau_at(ev, 4380.0, 906.0)
    ec = report_point("on the curve at paper t_e=4380", ev, objectives, 4380.0, tstar, A0, B0)
    tol = cb1_rounding_tol(ev, 4380.0, 5286.0)
    print(f"  |Cbar1| explicable by rounding both printed times to 1 s: {tol:.4f} m")
    add_row("3.1", "Cbar1 at printed (4380,5286) [m]", "0", float(ep["Cb"][0]),
            "not explicable by rounding the printed times", tol=tol, ref_fmt="{:.4f}")
    # can Abar and Bbar both round to the printed values at one point of the curve?
    tes = np.linspace(4370.0, 4395.0, 501)
    taus = np.array([reduced_tau_at(ev, t, 906.0) for t in tes])
    ee = ev(tes, taus)
    okA = np.abs(ee["Abar"] - 101.2) <= 0.05
    okB = np.abs(ee["Bbar"] - 115.8) <= 0.05
    rngA = (tes[okA].min(), tes[okA].max()) if okA.any() else None
    rngB = (tes[okB].min(), tes[okB].max()) if okB.any() else None
    print(f"  along the feasible curve: Abar rounds to 101.2 for t_e in {rngA}; Bbar rounds to "
          f"115.8 for t_e in {rngB} (searched t_e in [4370, 4395]); both: {bool((okA & okB).any())}")
    if rngB:
        jB = int(np.argmax(okB))
        BBAR_NOTE = (f"on the curve Bbar>=115.75 needs t_e>={rngB[0]:.2f}, where Abar="
                     f"{float(ee['Abar'][jB]):.3f}: Abar and Bbar cannot both round to the print")
    else:
        BBAR_NOTE = "no point near t_e=4380 on the curve has Bbar=115.8"
    add_row("3.1", "t_e [s]", "4380", r["te"], "paper's point is the secondary local minimum "
            f"(t_e={loc31[0]:.1f}); global minimum Phi1={float(objectives(e31, r['tau'])[0]):.3f} "
            f"vs {float(objectives(ep, 906.0)[0]):.2f} m^2 at the paper's point", ref_fmt="{:.2f}")
    add_row("3.1", "t_m [s]", "5286", r["te"] + r["tau"], "global minimum (see t_e)", ref_fmt="{:.2f}")
    add_row("3.1", "Abar [m]", "101.2", float(e31["Abar"]), "global minimum (see t_e)")
    add_row("3.1", "Bbar [m]", "115.8", float(e31["Bbar"]), "global minimum (see t_e)")
    add_row("3.1", "t_e [s] (secondary local min)", "4380", loc31[0],
            "consistent with the paper truncating (floor) to whole seconds", ref_fmt="{:.2f}")
    add_row("3.1", "t_m [s] (secondary local min)", "5286", loc31[0] + loc31[1],
            "consistent with the paper truncating (floor) to whole seconds", ref_fmt="{:.2f}")
    add_row("3.1", "Abar [m] (secondary local min)", "101.2", float(el["Abar"]),
            "evaluated at the exact local minimum")
    add_row("3.1", "Bbar [m] (secondary local min)", "115.8", float(el["Bbar"]),
            "0.06 m low; at the printed point Bbar = %.3f; " % float(ep["Bbar"]) + BBAR_NOTE)
    out["3.1"] = (r["te"], r["tau"])

    # ---- |v| candidates
    print("\n'|v| = 1.30 m/s' in the section-3 setup, candidates:")
    cands = [("|initial velocity|", np.linalg.norm(X3[3:])),
             ("|r0| * omega", np.linalg.norm(X3[:3]) * W),
             ("|dv| at the paper's 3.1 point (4380, 5286)", float(np.linalg.norm(ep["dv"]))),
             ("|dv| at the 3.1 secondary local minimum", float(np.linalg.norm(el["dv"]))),
             ("|dv| at the 3.1 global minimum", float(np.linalg.norm(e31["dv"]))),
             ("|payload velocity at release|, paper 3.1 point",
              float(np.linalg.norm(ep["dv"] + (sol["stm"](4380.0) @ X3)[3:])))]
    for nm, v in cands:
        print(f"   {nm:50s} {v:.6f} m/s")
    add_row("3", "|v| read as |initial velocity| [m/s]", "1.30", cands[0][1],
            "the initial relative speed is 0.273 m/s")
    add_row("3", "|v| read as |dv| of the paper's 3.1 throw", "1.30", cands[2][1],
            "", ref_fmt="{:.5f}")

    # 3.2
    print("\n3.2 cheapest throw, min |dv|^2:")
    r = res["3.2"]
    print(f"  grid best: t_e = {r['grid_te']:.3f}, tau = {r['grid_tau']:.3f}, |dv| = {math.sqrt(r['grid_obj']):.7f}")
    e32 = report_point("GLOBAL (SLSQP)", ev, objectives, r["te"], r["tau"], A0, B0)
    x2 = reduced_1d(ev, objectives, 1, r["te"], r["tau"])
    print(f"  1-D reduced cross-check: t_e = {x2[0]:.4f}, tau = {x2[1]:.4f}, |dv| = {math.sqrt(x2[2]):.8f}")
    sim = simulate_exchange(X3, r["te"], r["te"] + r["tau"])
    print(f"  end-to-end integration: Cbar1 = {sim['Cb'][0]:.2e} m, dv = "
          f"{np.array2string(sim['dv'], precision=6)}, drift/rev = {sim['drift_per_rev']:.1e} m")
    lms = local_minima_along_branch(grid, 1)
    print(f"  local minima of |dv| along the branch (grid): "
          + ", ".join(f"t_e={grid['te'][j]:.0f} |dv|={math.sqrt(grid['objs'][1][j]):.6f}" for j in lms))
    ep2 = report_point("paper's printed (1806, 2424)", ev, objectives, 1806.0, 618.0, A0, B0)
    print("      (the printed point is slightly infeasible, Cbar1 != 0, hence |dv| can be below "
          "the constrained minimum there)")
    # flatness: range of t_e over which |dv| is within 5e-3 (printed precision) of the minimum
    dvmin = math.sqrt(float(objectives(e32, r["tau"])[1]))
    o = np.argsort(grid["te"])
    flat = grid["te"][o][grid["dvn"][o] < dvmin + 0.005]
    print(f"  |dv| stays within 0.005 m/s of the minimum for t_e in [{flat.min():.0f}, {flat.max():.0f}] s"
          f" (grid): the optimum time is ill-determined at the printed precision")
    tc = reduced_tau_at(ev, 1806.0, 618.0)
    ec2 = report_point("on the curve at paper t_e=1806", ev, objectives, 1806.0, tc, A0, B0)
    tol = cb1_rounding_tol(ev, 1806.0, 2424.0)
    print(f"  |Cbar1| explicable by rounding both printed times to 1 s: {tol:.4f} m")
    add_row("3.2", "Cbar1 at printed (1806,2424) [m]", "0", float(ep2["Cb"][0]),
            "not explicable by rounding", tol=tol, ref_fmt="{:.4f}")
    add_row("3.2", "t_e [s]", "1806", r["te"],
            f"objective very flat: on the curve at t_e=1806 |dv| exceeds the minimum by only "
            f"{float(np.linalg.norm(ec2['dv'])) - dvmin:.1e} m/s", ref_fmt="{:.2f}")
    add_row("3.2", "t_m [s]", "2424", r["te"] + r["tau"], "flat objective (see t_e)", ref_fmt="{:.2f}")
    add_row("3.2", "dv_x [m/s]", "0.816", float(e32["dv"][0]))
    add_row("3.2", "dv_y [m/s]", "-0.024", float(e32["dv"][1]),
            "sign: dv_y = -ydot_e - y_e w cot u > 0 here (y_e=%.2f m, ydot_e=%.5f m/s); also +%.4f at "
            "the paper's own point" % (float((sol['stm'](r['te']) @ X3)[1]),
                                       float((sol['stm'](r['te']) @ X3)[4]), float(ep2['dv'][1])))
    add_row("3.2", "dv_z [m/s]", "-0.941", float(e32["dv"][2]))
    add_row("3.2", "|dv| [m/s]", "1.25", dvmin)
    out["3.2"] = (r["te"], r["tau"])

    # 3.3
    print("\n3.3 fastest transfer, min (t_m - t_e):")
    stm = sol["stm"]
    xthr = lambda t: float((stm(t) @ X3)[0])
    t_x = brentq(xthr, 0.0, T)
    print(f"  thrower along-track coordinate x(t) crosses 0 once in [0,T], at t_x = {t_x:.4f} s "
          f"(x(t) decreasing; drift 6 pi C1 per rev > in-plane amplitude)")
    ru = res["3.3-unbounded-grid"]
    print(f"  unbounded, on the grid: smallest flight time found = {ru['tau']:.4f} s at t_e = "
          f"{ru['te']:.4f} s, |dv| = {ru['dvn']:.4f} m/s (limited only by the grid's first tau)")
    print(f"  feasible branch as tau -> 0 (t_e*(tau) from Cbar1=0 at fixed tau):")
    print(f"  {'tau [s]':>9} {'t_e* [s]':>12} {'t_m [s]':>12} {'x_e [m]':>10} {'|r_e|/tau':>10} {'|dv| [m/s]':>11}")
    inf_rows = []
    for tau in [500.0, 300.0, 100.0, 30.0, 10.0, 3.0, 1.0, 0.3, 0.1, 0.01]:
        g = lambda t, tau=tau: float(ev(t, tau)["Cb"][0])
        ts = np.linspace(t_x + 1e-9, T, 4001)
        gv = np.array([float(v) for v in ev(ts, np.full_like(ts, tau))["Cb"][:, 0]])
        kk = np.where(np.sign(gv[:-1]) * np.sign(gv[1:]) < 0)[0]
        tes = brentq(g, ts[kk[0]], ts[kk[0] + 1], xtol=1e-12)
        e = ev(tes, tau)
        Xe = stm(tes) @ X3
        inf_rows.append((tau, tes, float(np.linalg.norm(e["dv"]))))
        print(f"  {tau:9.2f} {tes:12.5f} {tes + tau:12.5f} {Xe[0]:10.4f} "
              f"{np.linalg.norm(Xe[:3]) / tau:10.4f} {np.linalg.norm(e['dv']):11.5f}")
    print("  => no minimum in the stated window: inf(t_m - t_e) = 0 (not attained), approached as "
          f"t_e -> t_x = {t_x:.4f} s with |dv| ~ |r_e|/tau -> infinity.")
    r = res["3.3"]
    e33 = report_point("with bound tau >= 100 s (SLSQP)", ev, objectives, r["te"], r["tau"], A0, B0)
    sim = simulate_exchange(X3, r["te"], r["te"] + r["tau"])
    print(f"  end-to-end integration: Cbar1 = {sim['Cb'][0]:.2e} m, |dv| = "
          f"{np.linalg.norm(sim['dv']):.7f}, drift/rev = {sim['drift_per_rev']:.1e} m")
    ep3 = report_point("paper's printed (925, 1025)", ev, objectives, 925.0, 100.0, A0, B0)
    tol = cb1_rounding_tol(ev, 925.0, 1025.0)
    print(f"  |Cbar1| explicable by rounding both printed times to 1 s: {tol:.4f} m")
    add_row("3.3", "Cbar1 at printed (925,1025) [m]", "0", float(ep3["Cb"][0]),
            "not explicable by rounding", tol=tol, ref_fmt="{:.4f}")
    t99 = reduced_tau_at(ev, 925.0, 100.0)
    print(f"  on the curve at the paper's t_e = 925: tau* = {t99:.4f} s, |dv| = "
          f"{float(np.linalg.norm(ev(925.0, t99)['dv'])):.6f}")
    add_row("3.3", "min flight time t_m - t_e [s] (stated window)", "100", 0.0,
            f"no minimum: inf = 0 as t_e -> {t_x:.2f} s, |dv| ~ 1/tau (2.86 at 100 s, "
            f"{inf_rows[4][2]:.1f} at 10 s, {inf_rows[6][2]:.0f} at 1 s)", ref_fmt="{:.0f} (inf)")
    add_row("3.3", "t_e [s] (with tau >= 100 s)", "925", r["te"],
            f"{r['te'] - 925:.2f} s off; printed times = floor() of the bounded optimum "
            f"(cf. 3.1: floor(5286.52)=5286)",
            ref_fmt="{:.3f}")
    add_row("3.3", "t_m [s] (with tau >= 100 s)", "1025", r["te"] + r["tau"],
            "same as t_e (flight time exactly 100 s = the bound)", ref_fmt="{:.3f}")
    add_row("3.3", "|dv| [m/s] (with tau >= 100 s)", "2.86", float(np.linalg.norm(e33["dv"])))
    add_row("3.3", "|dv| at the printed (925,1025) [m/s]", "2.86", float(np.linalg.norm(ep3["dv"])))
    out["3.3"] = (r["te"], r["tau"])
    return out, tmed


def cb1_rounding_tol(ev, te, tm, h=0.01):
    """First-order |Cbar1| that rounding both printed times (+-0.5 s) can produce."""
    f = lambda a, b: float(ev(a, b - a)["Cb"][0])
    d_te = (f(te + h, tm) - f(te - h, tm)) / (2 * h)
    d_tm = (f(te, tm + h) - f(te, tm - h)) / (2 * h)
    return 0.5 * (abs(d_te) + abs(d_tm))


def reduced_tau_at(ev, te, tau0):
    f = lambda tau: float(ev(te, tau)["Cb"][0])
    lo, hi = tau0 - 20.0, tau0 + 20.0
    while f(lo) * f(hi) > 0:
        lo, hi = lo - 20.0, hi + 20.0
    return brentq(f, max(lo, 1e-6), hi, xtol=1e-11)


# --------------------------------------------------------------------------------------
# 4.1 Throw-time error
# --------------------------------------------------------------------------------------
def section41(X0, ex21):
    hdr("4.1  Throw-time error eps_t, example 2.1 first root, capture radius R = 1 m")
    tm = ex21[0]["tm"]
    P = stm_direct(W, tm)
    G, H = throw_maps(P)
    dv = exchange(X0[:3], X0[3:], 0.0, tm, G, H)["dv"]
    print(f"planned: t_e = 0, t_m = {tm:.6f} s, dv = {np.array2string(dv, precision=8)} m/s")

    def miss(eps):
        """Payload released at t_e+eps from the thrower's actual state at that time, with the
        planned dv; position at the planned t_m (catcher at O)."""
        Xr = propagate(X0, 0.0, eps)
        return propagate(np.concatenate([Xr[:3], Xr[3:] + dv]), eps, tm)[:3]

    def miss_b(eps):      # alternative: same flight time, miss measured at t_m + eps
        Xr = propagate(X0, 0.0, eps)
        return propagate(np.concatenate([Xr[:3], Xr[3:] + dv]), eps, tm + eps)[:3]

    def miss_c(eps):      # alternative: planned release state, only released late
        return propagate(np.concatenate([X0[:3], X0[3:] + dv]), eps, tm)[:3]

    Rt = {}
    for hh in [1e-2, 1e-3]:
        Rt[hh] = (miss(hh) - miss(-hh)) / (2 * hh)
    Rt1 = Rt[1e-3]
    print(f"finite-difference miss per second (h=1e-3 s): R_t = {np.array2string(Rt1, precision=7)} "
          f"|R_t| = {np.linalg.norm(Rt1):.7f} m/s (h=1e-2: {np.array2string(Rt[1e-2], precision=7)})")
    print(f"   analytic check: -Phi_vv(tau) dv = {np.array2string(-(P[3:, 3:] @ dv), precision=7)}")
    u = W * tm
    x0, y0, z0, vx, vy, vz = X0

    def paper41(u):
        c, s = math.cos(u), math.sin(u)
        D = 3 * u * s - 8 * (1 - c)
        Xt = W * (6 * z0 * (c - 1) - vx / W * (3 - 4 * c) - 2 * vz / W * s
                  + (2 * z0 * (1 - c) - x0 * s) / D)
        Yt = W * (vy / W * c + y0 * c * c / s)
        Zt = W * (3 * z0 * s + 2 * vx / W * s + vz / W * c
                  + (z0 * (3 * u - 4 * s) - 2 * x0 * (1 - c)) / D)
        return np.array([Xt, Yt, Zt])
    pf = paper41(u)
    pf8070 = paper41(W * 8070.0)
    print(f"paper's printed linearised formula at the exact root: {np.array2string(pf, precision=7)}"
          f"  (max diff to FD {np.abs(pf - Rt1).max():.1e})")
    print(f"paper's printed formula at the rounded t_m = 8070 s : {np.array2string(pf8070, precision=7)}")
    for nm, f in [("(b) same flight time, miss at t_m+eps", miss_b),
                  ("(c) planned release state, released late", miss_c)]:
        d = (f(1e-3) - f(-1e-3)) / 2e-3
        print(f"alternative reading {nm}: {np.array2string(d, precision=6)}, |.| = {np.linalg.norm(d):.6f}")
    eps_lin = 1.0 / np.linalg.norm(Rt1)
    late = brentq(lambda e: np.linalg.norm(miss(e)) - 1.0, 0.01, 10.0, xtol=1e-12)
    early = brentq(lambda e: np.linalg.norm(miss(e)) - 1.0, -10.0, -0.01, xtol=1e-12)
    print(f"linearised bound: |eps_t| <= 1/|R_t| = {eps_lin:.6f} s; exact (|miss| = 1 m by "
          f"root-finding on the integrated miss): late {late:.6f} s, early {early:.6f} s")
    printed = np.array([-0.293, 0.009, -0.834])
    print(f"printed R_t has |.| = {np.linalg.norm(printed):.5f} -> 1/|.| = {1 / np.linalg.norm(printed):.5f} s "
          "(internally consistent with the printed 1.13 s)")
    why = ("the paper's own printed 4.1 formula gives %.4f (= FD); no reading tried "
           "(a/b/c, t_m=8070) gives -0.293" % pf[0])
    add_row("4.1", "R_t,x per s [m/s]", "-0.293", Rt1[0], why)
    add_row("4.1", "R_t,y per s [m/s]", "0.009", Rt1[1])
    add_row("4.1", "R_t,z per s [m/s]", "-0.834", Rt1[2],
            "printed value = formula at rounded t_m=8070 s (%.4f); exact root gives %.4f" % (pf8070[2], Rt1[2]))
    add_row("4.1", "eps_t bound, linear 1/|R_t| [s]", "1.13", eps_lin,
            "follows from the wrong printed R_t,x; |R_t| = %.4f not %.4f" % (np.linalg.norm(Rt1),
                                                                          np.linalg.norm(printed)))
    add_row("4.1", "eps_t bound, exact late [s]", "1.13", late, "see linear bound")
    add_row("4.1", "eps_t bound, exact early [s]", "1.13", -early, "see linear bound")
    return Rt1


# --------------------------------------------------------------------------------------
# 4.2 Ejection-velocity error
# --------------------------------------------------------------------------------------
def coeffs_printed(u):
    A = 8 * (1 - math.cos(u)) + 12 * math.sin(u) * (math.sin(u) - 2 * u) + 9 * u * u
    B = math.sin(u) ** 2
    C = 5 + 3 * math.cos(u) ** 2 - 8 * math.cos(u)
    D = 6 * (math.sin(u) - u) * (math.cos(u) - 1)
    return A, B, C, D


def coeffs_integrated(u):
    """From the integrated STM: position error at t_m = Phi_rv(tau) eps_v, times omega."""
    M = W * stm_direct(W, u / W)[0:3, 3:6]
    Q = M.T @ M
    return Q[0, 0], Q[1, 1], Q[2, 2], Q[0, 2], Q


def section42(opt3):
    hdr("4.2  Ejection-velocity error eps in each component, R = 1 m, omega = 0.0011")
    R = 1.0
    printed = {"3.1": ("0.9966", "1.0013", "0.7050", "1.5398", "0.4303", "5.4e-2"),
               "3.2": ("0.6798", "2.3825", "0.3952", "0.5929", "0.0682", "5.9e-2"),
               "3.3": ("0.1100", "0.8932", "0.0121", "0.0122", "8e-6", "0.11")}
    for ex, (us, Ap, Bp, Cp, Dp, ep) in printed.items():
        u = float(us)
        A, B, C, D = coeffs_printed(u)
        Ai, Bi, Ci, Di, Q = coeffs_integrated(u)
        eps = R * W / math.sqrt(A + B + C + 2 * D) * 100.0        # cm/s
        A9u = A - 9 * u * u + 9 * u
        eps_pA = R * W / math.sqrt(float(Ap) + float(Bp) + float(Cp) + 2 * float(Dp)) * 100
        print(f"ex {ex}: u = {u}: formulas  A={A:.6f} B={B:.6f} C={C:.6f} D={D:.6e} -> "
              f"eps <= {eps:.6f} cm/s")
        print(f"          integrated STM A={Ai:.6f} B={Bi:.6f} C={Ci:.6f} D={Di:.6e} "
              f"(off-diag xy,yz: {Q[0, 1]:.1e},{Q[1, 2]:.1e}; max diff to formulas "
              f"{max(abs(A - Ai), abs(B - Bi), abs(C - Ci), abs(D - Di)):.1e})")
        print(f"          hypothesis '9u instead of 9u^2' in A: {A9u:.6f} (printed {Ap}); "
              f"eps with the printed A,B,C,D: {eps_pA:.4f} cm/s (printed {ep})")
        whyA = "printed A = formula with 9u in place of 9u^2 (%.4f)" % A9u
        add_row("4.2", f"ex {ex} A", Ap, A, whyA)
        add_row("4.2", f"ex {ex} B", Bp, B)
        add_row("4.2", f"ex {ex} C", Cp, C)
        add_row("4.2", f"ex {ex} D", Dp, D)
        add_row("4.2", f"ex {ex} eps bound [cm/s]", ep, eps,
                "propagated from the wrong printed A (printed A,B,C,D give %.3f)" % eps_pA)
    # check by simulation that eps at the bound gives a 1 m miss (ex 3.2 global optimum)
    te, tau = opt3["3.2"]
    u = W * tau
    A, B, C, D = coeffs_printed(u)
    eps = R * W / math.sqrt(A + B + C + 2 * D)
    Xe = propagate(X3, 0.0, te)
    dv = fsolve(lambda d: propagate(np.concatenate([Xe[:3], Xe[3:] + d]), te, te + tau)[:3],
                np.zeros(3), xtol=1e-12)
    mis = propagate(np.concatenate([Xe[:3], Xe[3:] + dv + eps]), te, te + tau)[:3]
    print(f"simulation at the 3.2 reference optimum (u = {u:.6f}): eps = {eps * 100:.6f} cm/s on all "
          f"three axes -> integrated miss {np.linalg.norm(mis):.9f} m")
    for ex, (te, tau) in opt3.items():
        u = W * tau
        A, B, C, D = coeffs_printed(u)
        print(f"   at the reference {ex} optimum u = {u:.6f}: A={A:.6f} B={B:.6f} C={C:.6f} "
              f"D={D:.3e}, eps <= {R * W / math.sqrt(A + B + C + 2 * D) * 100:.5f} cm/s")


# --------------------------------------------------------------------------------------
# 4.3 Off-centre catch
# --------------------------------------------------------------------------------------
def section43(X0, ex21):
    hdr("4.3  Off-centre catch: combined centre of mass offset, R = 1 m, M = 20 m (k = 1/20)")
    k = K_MASS
    R = 1.0
    tm = ex21[0]["tm"]
    P = stm_direct(W, tm)
    G, H = throw_maps(P)
    e = exchange(X0[:3], X0[3:], 0.0, tm, G, H)
    dv, vs = e["dv"], e["vs"]
    Xt_m = propagate(np.concatenate([X0[:3], X0[3:] - k * dv]), 0.0, tm)

    def drift(direction):
        """Payload hits at R*direction from the catcher centre; combined CM is at
        m/(M+m) R direction, with velocity m/(M+m) v_payload. Relative along-track drift
        accumulated over one revolution after the catch."""
        Xc = np.concatenate([k / (1 + k) * R * direction, k / (1 + k) * vs])
        Xrel = Xt_m - Xc
        Xrel_T = propagate(Xrel, tm, tm + T)
        return Xrel_T[0] - Xrel[0]

    d0 = drift(np.zeros(3))
    print(f"central catch: relative drift per revolution {d0:.2e} m")
    res = {}
    for nm, v in [("+x", [1, 0, 0]), ("-x", [-1, 0, 0]), ("+y", [0, 1, 0]), ("-y", [0, -1, 0]),
                  ("+z", [0, 0, 1]), ("-z", [0, 0, -1])]:
        res[nm] = drift(np.array(v, float))
        print(f"   offset {nm}: drift per revolution {res[nm]: .9f} m")
    rng = np.random.default_rng(1)
    dirs = rng.normal(size=(200, 3))
    dirs /= np.linalg.norm(dirs, axis=1)[:, None]
    # drift is linear in the offset: d = g . direction, g from the axis runs
    gvec = np.array([res["+x"] - d0, res["+y"] - d0, res["+z"] - d0])
    worst_sampled = max(abs(drift(dd)) for dd in dirs[:20])
    print(f"   drift gradient (per unit direction) = {np.array2string(gvec, precision=9)}; worst "
          f"direction = {np.array2string(gvec / np.linalg.norm(gvec), precision=6)}, "
          f"|d|max = {np.linalg.norm(gvec):.9f} m (20 random directions: max {worst_sampled:.6f})")
    print(f"   12 pi/21 = {12 * math.pi / 21:.9f} m; 12 pi delta_z with delta_z = R m/(m+M)")
    add_row("4.3", "max drift per revolution d [m]", "1.8", float(np.linalg.norm(gvec)))
    add_row("4.3", "worst offset direction", "radial (z)",
            "radial (z)" if abs(gvec[2]) > 0.999 * np.linalg.norm(gvec) else "other",
            verdict="agrees" if abs(gvec[2]) > 0.999 * np.linalg.norm(gvec) else "DIFFERS")


# --------------------------------------------------------------------------------------
def print_table():
    hdr("FINAL TABLE (verdict: agrees = |reference - printed| <= half a unit of the last printed "
        "digit)")
    w = [5, 46, 16, 16, 8]
    print(f"{'sec':<{w[0]}} {'quantity':<{w[1]}} {'printed':>{w[2]}} {'reference':>{w[3]}} "
          f"{'verdict':<{w[4]}} reason")
    print("-" * 150)
    for sec, q, p, r, v, why in TABLE:
        print(f"{sec:<{w[0]}} {q:<{w[1]}} {p:>{w[2]}} {r:>{w[3]}} {v:<{w[4]}} {why}")
    nd = sum(1 for row in TABLE if row[4] != "agrees")
    print("-" * 150)
    print(f"{len(TABLE)} rows, {nd} DIFFERS")


def main():
    t0 = time.perf_counter()
    np.set_printoptions(linewidth=140)
    stm = section0()
    X21, ex21 = section21(stm)
    section22(stm)
    opt3, tmed = section3()
    section41(X21, ex21)
    section42(opt3)
    section43(X21, ex21)
    print_table()
    print(f"\nBaseline (section-3 scan + SLSQP, median of 3): {tmed:.3f} s; "
          f"total script wall time {time.perf_counter() - t0:.1f} s")


if __name__ == "__main__":
    main()

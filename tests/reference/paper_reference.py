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

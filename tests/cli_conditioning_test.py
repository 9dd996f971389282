#!/usr/bin/env python3
"""Conditioning of throws through the CLI (issue 25, item 11): the conditioning block and the
ill-conditioned warning, search.max_miss_sensitivity (bound and bad values), and truth --retarget
naming conditioning as the cause.

Usage: cli_conditioning_test.py MASSX ROOT. Expected values come from the test's own CW closed
form (Clohessy & Wiltshire 1960), not from massx: the singular values of Phi_rv(tau) in the
paper's frame, in plane [[4s - 3u, -2(1 - c)], [2(1 - c), s]] / w, out of plane s / w.
"""
import json
import math
import os
import tempfile

from cli_util import MASSX, ROOT, check, failures, finish, run  # noqa: E402
DATA = os.path.join(ROOT, "tests", "data", "conditioning")
ILL = os.path.join(DATA, "ill_conditioned.json")
WELL_FAILS = os.path.join(DATA, "well_conditioned_retarget_fails.json")



def singular_values(tau, w):
    """sigma_max, sigma_min of Phi_rv and the in-plane condition number, from M^T M's eigenvalues."""
    u = w * tau
    s, c = math.sin(u), math.cos(u)
    a, b, d, e = (4 * s - 3 * u) / w, -2 * (1 - c) / w, 2 * (1 - c) / w, s / w
    p, q, r = a * a + d * d, a * b + d * e, b * b + e * e
    mid, rad = 0.5 * (p + r), math.hypot(0.5 * (p - r), q)
    hi, lo = math.sqrt(mid + rad), math.sqrt(max(0.0, mid - rad))
    return max(hi, abs(s / w)), min(lo, abs(s / w)), hi / lo


def with_search(path, name, **keys):
    s = json.load(open(path))
    s.setdefault("search", {}).update(keys)
    out = os.path.join(tmp, name)
    json.dump(s, open(out, "w"))
    return out


with tempfile.TemporaryDirectory() as tmp:
    # 1. every reported throw carries its conditioning; the warning exactly when it is ill-conditioned
    c = run("solve-drift-stop", ILL, "--roots", "1", "--json")
    j = json.loads(c.stdout)
    root, w = j["solutions"][0], j["mean_motion"]
    smax, smin, cond = singular_values(root["flight_time"], w)
    k = root["conditioning"]
    check(c.returncode == 0 and abs(k["miss_per_dv"] - smax) <= 1e-8 * smax
          and abs(k["dv_per_miss"] - 1 / smin) <= 1e-6 / smin and abs(k["condition_number"] - cond) <= 1e-6 * cond,
          f"solve-drift-stop root: miss_per_dv {k['miss_per_dv']:.6g} = sigma_max {smax:.6g}, "
          f"condition number {k['condition_number']:.6g} = {cond:.6g}")
    check(cond > 1000 and k["ill_conditioned"] is True, "the near-singular root is ill-conditioned")
    warn = [x for x in j["warnings"] if x["quantity"] == "ill_conditioned_throw"]
    x_m = f"{1e-3 * smax:.3g}"
    check(len(warn) == 1 and warn[0]["threshold"] == 1000
          and f"the throw is ill-conditioned: 1 mm/s of dv error moves the catch by up to {x_m} m" in warn[0]["message"],
          f"the JSON warning says 1 mm/s moves the catch by {x_m} m")
    t = run("solve-drift-stop", ILL, "--roots", "1")
    check(f"warning: root 1: the throw is ill-conditioned: 1 mm/s of dv error moves the catch by up to {x_m} m" in t.stderr
          and "conditioning: 1 mm/s of dv error moves the catch by up to" in t.stdout and "ILL-CONDITIONED" in t.stdout,
          "the text report has the conditioning line and the warning on stderr")
    # the same throw as exchange, as optimize's optimum and as truth's plan
    e = run("exchange", ILL, "--tm", repr(root["t_m"]), "--json")
    je = json.loads(e.stdout)
    check(e.returncode == 0 and je["throw"]["conditioning"]["ill_conditioned"] is True
          and any(x["quantity"] == "ill_conditioned_throw" for x in je["warnings"]), "exchange: conditioning and warning")
    tr = run("truth", ILL, "--plan", "drift-stop", "--json")
    jt = json.loads(tr.stdout)
    check(abs(jt["plan"]["conditioning"]["miss_per_dv"] - smax) <= 1e-8 * smax
          and any(x["quantity"] == "ill_conditioned_throw" for x in jt["warnings"]), "truth: the plan's conditioning")
    # a short, well-conditioned throw: no warning
    paper = os.path.join(ROOT, "configs", "paper-2.1.json")
    e = run("exchange", paper, "--tm", "2856", "--json")
    je = json.loads(e.stdout)
    smax2, _, cond2 = singular_values(2856.0, 0.0011)
    check(e.returncode == 0 and cond2 < 1000 and je["throw"]["conditioning"]["ill_conditioned"] is False
          and abs(je["throw"]["conditioning"]["miss_per_dv"] - smax2) <= 1e-8 * smax2
          and not any(x["quantity"] == "ill_conditioned_throw" for x in je["warnings"]),
          f"a half-revolution throw (condition number {cond2:.3g}): no warning")
    # the miss per second of throw-time error: -Phi_vv(tau) dv, by the test's own closed form
    u = 0.0011 * 2856.0
    dv = je["throw"]["dv"]
    want = [-((4 * math.cos(u) - 3) * dv[0] - 2 * math.sin(u) * dv[2]), -math.cos(u) * dv[1],
            -(2 * math.sin(u) * dv[0] + math.cos(u) * dv[2])]
    got = je["throw"]["conditioning"]["miss_per_throw_time"]
    check(max(abs(a - b) for a, b in zip(got, want)) <= 1e-12, "miss_per_throw_time = -Phi_vv dv")

    # 2. search.max_miss_sensitivity bounds it
    for bad, why in ((-1, "must be positive, got -1"), (0, "must be positive, got 0"), ("big", "must be a number")):
        c = run("solve-drift-stop", with_search(paper, "bad.json", max_miss_sensitivity=bad))
        check(c.returncode == 2 and "/search/max_miss_sensitivity" in c.stderr and why in c.stderr,
              f"max_miss_sensitivity = {bad!r} is refused with exit 2 naming the key")
    c = run("solve-drift-stop", with_search(paper, "low.json", max_miss_sensitivity=20000), "--json")
    j = json.loads(c.stdout)
    check(c.returncode == 1 and j["rejected_sensitivity"] == 2
          and "within max_miss_sensitivity = 20000 m per m/s" in j["reason"],
          "solve-drift-stop: both paper-2.1 roots (sigma_max 2.3e4, 4.1e4) above 20000 are dropped, exit 1")
    c = run("solve-drift-stop", with_search(paper, "mid.json", max_miss_sensitivity=30000), "--json")
    j = json.loads(c.stdout)
    check(c.returncode == 0 and j["rejected_sensitivity"] == 1 and len(j["solutions"]) >= 1
          and all(r["conditioning"]["miss_per_dv"] <= 30000 for r in j["solutions"])
          and j["window"]["max_miss_sensitivity"] == 30000,
          "solve-drift-stop: the 2.45-rev root above 30000 is dropped, the 1.41-rev one kept")
    p3 = os.path.join(ROOT, "configs", "paper-3.json")
    free = json.loads(run("optimize", "min-dv", p3, "--json").stdout)["best"]
    fs = free["conditioning"]["miss_per_dv"]
    bound = 0.5 * fs
    c = run("optimize", "min-dv", with_search(p3, "opt.json", max_miss_sensitivity=bound), "--json")
    j = json.loads(c.stdout)
    b = j.get("best", {})
    bs = singular_values(b.get("flight_time", 1.0), j.get("mean_motion", 1.0))[0] if b else math.inf
    check(c.returncode == 0 and bs <= bound * (1 + 1e-9) and b["dv_norm"] >= free["dv_norm"]
          and j["window"]["max_miss_sensitivity"] == bound and "max_miss_sensitivity" in b["active_bounds"],
          f"optimize min-dv with max_miss_sensitivity {bound:.6g} (half the free optimum's {fs:.6g}): "
          f"sigma_max {bs:.6g} on it (an active bound), |dv| no better")
    c = run("optimize", "min-dv", with_search(p3, "tiny.json", max_miss_sensitivity=1e-3))
    out = c.stdout + c.stderr
    check(c.returncode == 1 and "miss sensitivity of at most 0.001 m per m/s" in out
          and "the miss sensitivity binds" in out and "raise search.max_miss_sensitivity to at least" in out,
          "optimize with an unreachable bound: exit 1, that bound binds, the key to raise")

    # 3. truth --retarget that fails says when conditioning is the cause
    c = run("truth", ILL, "--plan", "drift-stop", "--retarget", "--json")
    j = json.loads(c.stdout) if c.stdout.strip() else {}
    check(c.returncode == 1 and "the cause is likely the conditioning of the plan" in c.stderr
          and j.get("retarget", {}).get("ill_conditioned") is True,
          "ill-conditioned plan: retarget fails (exit 1) naming conditioning as the cause")
    c = run("truth", WELL_FAILS, "--plan", "drift-stop", "--retarget", "--json")
    j = json.loads(c.stdout) if c.stdout.strip() else {}
    check(c.returncode == 1 and "conditioning" not in c.stderr and j.get("retarget", {}).get("ill_conditioned") is False,
          "well-conditioned plan whose retarget fails: conditioning is not blamed")

finish()

#!/usr/bin/env python3
"""The safety block and each satellite's velocity change, through the command line, on every
entry path (exchange, each solve-drift-stop root, each optimum, truth), against a check that
shares no code with massx: the CW motion in closed form in numpy, sampled densely from the
events' states that massx prints, and the momentum bookkeeping of the throw and the catch.

Usage: cli_safety_test.py MASSX CONFIGS_DIR (numpy: Debian's python3-numpy)."""

import atexit
import json
import math
import os
import shutil
import subprocess
import sys
import tempfile

import numpy as np

MASSX, CONFIGS = sys.argv[1], sys.argv[2]
TMP = tempfile.mkdtemp(prefix="massx-safety-")
atexit.register(shutil.rmtree, TMP, ignore_errors=True)
W = 0.0011
T = 2 * math.pi / W
failures = []


def check(cond, what):
    print(("ok:   " if cond else "FAIL: ") + what)
    if not cond:
        failures.append(what)


def run(*args):
    p = subprocess.run([MASSX, *map(str, args)], capture_output=True, text=True, timeout=300)
    return p.returncode, p.stdout, p.stderr


def run_json(*args):
    rc, out, err = run(*args, "--json")
    if rc != 0:
        sys.exit(f"massx {' '.join(map(str, args))}: exit {rc}: {err}")
    return json.loads(out)


def cw(state, tau):
    """Positions (n x 3) of the CW motion through `state` (x along-track, y normal, z radial;
    paper frame) after tau seconds (an array): eq. (1) integrated by hand."""
    x0, y0, z0, vx, vy, vz = state
    tau = np.asarray(tau, dtype=float)
    c, s = np.cos(W * tau), np.sin(W * tau)
    zb = 4 * z0 + 2 * vx / W
    z = zb + (z0 - zb) * c + vz / W * s
    x = x0 + (vx + 2 * W * z0 - 2 * W * zb) * tau - 2 * ((z0 - zb) * s + vz / W * (1 - c))
    y = y0 * c + vy / W * s
    return np.stack([x, y, z], axis=-1)


def cw_velocity(state, tau):
    """The velocity of the same motion: ż by differentiation, ẋ = ẋ0 + 2ω (z0 − z) from the
    first integral of x'' + 2ω z' = 0."""
    x0, y0, z0, vx, vy, vz = state
    c, s = math.cos(W * tau), math.sin(W * tau)
    zb = 4 * z0 + 2 * vx / W
    z = zb + (z0 - zb) * c + vz / W * s
    return np.array([vx + 2 * W * (z0 - z), -W * y0 * s + vy * c, -W * (z0 - zb) * s + vz * c])


def st(ev):
    return np.array(ev["position"] + ev["velocity"], dtype=float)


def brute(rel_fn, t0, t1, n):
    """min |rel(t)| on n samples of [t0, t1] and the bound on how much lower the true minimum
    can be (largest speed x half the spacing)."""
    t = np.linspace(t0, t1, n)
    d = np.linalg.norm(rel_fn(t), axis=1)
    speed = np.linalg.norm(np.diff(rel_fn(t), axis=0), axis=1).max() / (t[1] - t[0])
    return d.min(), speed * (t[1] - t[0]), t, d


def interior_minimum(d):
    """The smallest strict local minimum of a sampled distance, None if there is none."""
    inner = (d[1:-1] < d[:-2]) & (d[1:-1] < d[2:])
    return d[1:-1][inner].min() if inner.any() else None


def check_exchange(label, ex, ev, masses):
    """ex: an exchange's throw object with "safety"; ev: its events (paper frame)."""
    t_e, t_m = ex["t_e"], ex["t_m"]
    thr_e, cat_m = st(ev["thrower_after"]), st(ev["catcher_before"])
    rel_flight = lambda t: cw(thr_e, t - t_e) - cw(cat_m, t - t_m)
    thr_m = np.concatenate([cw(thr_e, t_m - t_e), cw_velocity(thr_e, t_m - t_e)])
    cat_after = st(ev["catcher_after"])
    revs = ex["safety"]["horizon_revs"]
    rel_after = lambda t: cw(thr_m, t - t_m) - cw(cat_after, t - t_m)
    b1, s1, _, _ = brute(rel_flight, t_e, t_m, 400001)
    b2, s2, _, _ = brute(rel_after, t_m, t_m + revs * T, 2000001)
    want, slack = min(b1, b2), max(s1, s2)
    got = ex["safety"]["min_distance"]["distance"]
    check(want - slack - 1e-9 <= got <= want + 1e-9,
          f"{label}: closest thrower-catcher {got:.6f} m, dense sampling {want:.6f} m (-{slack:.1e})")
    # passive: the radial-cross-track plane over one period after the catch
    t = np.linspace(t_m, t_m + T, 400001)
    rn = rel_after(t)[:, 1:]
    d = np.linalg.norm(rn, axis=1)
    got = ex["safety"]["passive"]["min_radial_cross_track"]["distance"]
    check(abs(got - d.min()) < 1e-4 * (1 + d.min()),
          f"{label}: radial/cross-track minimum {got:.6f} m, dense sampling {d.min():.6f} m")
    # the payload during the flight
    pay = st(ev["payload_release"])
    for key, other, name in (("payload_thrower", lambda tt: cw(thr_e, tt - t_e), "thrower"),
                             ("payload_catcher", lambda tt: cw(cat_m, tt - t_m), "catcher")):
        tt = np.linspace(t_e, t_m, 400001)
        dd = np.linalg.norm(cw(pay, tt - t_e) - other(tt), axis=1)
        want = interior_minimum(dd)
        got = ex["safety"][key]
        if want is None:
            check(not got["found"], f"{label}: payload-{name}: no local minimum, massx says found={got['found']}")
        else:
            check(got["found"] and abs(got["distance"] - want) < 1e-3,
                  f"{label}: payload-{name}: local minimum {want:.4f} m, massx {got}")
    # momentum: the thrower recoils by -(m/M_t) dv, the catcher takes m/(M_c+m) of the
    # payload's velocity relative to it at the catch
    mt, mc, mp = masses
    dv = np.array(ex["dv"])
    check(np.allclose(np.array(ex["thrower_dv"]), -(mp / mt) * dv, rtol=0, atol=1e-12),
          f"{label}: thrower's velocity change is -(m/M_t) dv")
    vp, vc = np.array(ev["payload_arrival"]["velocity"]), np.array(ev["catcher_before"]["velocity"])
    check(np.allclose(np.array(ex["catcher_dv"]), mp / (mc + mp) * (vp - vc), rtol=0, atol=1e-12),
          f"{label}: catcher's velocity change is m/(M_c+m) of the payload's relative velocity")


def main():
    p21 = os.path.join(CONFIGS, "paper-2.1.json")
    p3 = os.path.join(CONFIGS, "paper-3.json")
    masses = (20.0, 20.0, 1.0)
    ds = run_json("solve-drift-stop", p21, "--roots", 2)
    for i, sol in enumerate(ds["solutions"]):
        ex = run_json("exchange", p21, "--te", repr(sol["t_e"]), "--tm", repr(sol["t_m"]))
        check(ex["safety"] == sol["safety"], f"2.1 root {i + 1}: solve-drift-stop's safety is exchange's")
        check_exchange(f"2.1 root {i + 1}", {**ex["throw"], "safety": ex["safety"]}, ex["events"], masses)
    with open(p3) as f:
        sc3 = json.load(f)
    m3 = (sc3["thrower"]["mass"], sc3["catcher"]["mass"], sc3["payload"]["mass"])
    for obj in ("closest", "min-dv"):
        op = run_json("optimize", obj, p3)
        for k, o in enumerate(op["local_optima"]):
            ex = run_json("exchange", p3, "--te", repr(o["t_e"]), "--tm", repr(o["t_m"]))
            check(ex["safety"] == o["safety"], f"3 {obj} optimum {k + 1}: optimize's safety is exchange's")
            check_exchange(f"3 {obj} optimum {k + 1}", {**ex["throw"], "safety": ex["safety"]}, ex["events"], m3)
    # truth: the CW plan's safety
    iss = os.path.join(CONFIGS, "paper-2.1-iss.json")
    tr = run_json("truth", iss, "--plan", "drift-stop")
    ex = run_json("exchange", iss, "--te", repr(tr["plan"]["t_e"]), "--tm", repr(tr["plan"]["t_m"]))
    check(tr["safety"] == ex["safety"], "truth reports the CW plan's safety, as exchange does")
    tmd = tr["truth"]["min_distance"]
    rc, text, err = run("truth", iss, "--plan", "drift-stop")
    check(tr["plan"]["t_e"] <= tmd["t"] <= tr["plan"]["t_m"] + 10 * T * (1 + 1e-9) and 0 < tmd["distance"] and
          f"in truth: closest thrower-catcher {tmd['distance']:.3f} m" in text,
          "truth: the closest approach in the integrated motion, in JSON and in the text")
    short_t = run_json("truth", iss, "--plan", "drift-stop", "--safety-revs", "1")["truth"]["min_distance"]
    check(short_t["distance"] >= tmd["distance"] and short_t["t"] <= tr["plan"]["t_m"] + T * (1 + 1e-9),
          "truth --safety-revs 1: the truth minimum over the shorter horizon")
    # the horizon: explicit values, and a shorter one cannot find a closer approach
    short = run_json("exchange", p21, "--safety-revs", "2")
    long_ = run_json("exchange", p21, "--safety-revs", "10")
    default = run_json("exchange", p21)
    check(default["safety"] == long_["safety"], "--safety-revs defaults to 10")
    check(short["safety"]["horizon_revs"] == 2 and abs(short["safety"]["horizon"] - 2 * T) < 1e-6,
          "--safety-revs 2: a horizon of 2 revolutions")
    check(short["safety"]["min_distance"]["distance"] >= long_["safety"]["min_distance"]["distance"],
          "a longer horizon never finds a farther closest approach")
    check_exchange("2.1 scenario times, 2 revolutions", {**short["throw"], "safety": short["safety"]},
                   short["events"], masses)
    # a frame other than the paper's: the same physical states in rsw (radial, along-track,
    # normal = paper z, x, y) give the same distances and velocity-change magnitudes, and the
    # vectors come out in rsw
    with open(p21) as f:
        sc = json.load(f)
    rsw = json.loads(json.dumps(sc))
    rsw["frame"], rsw["name"] = "rsw", "paper-2.1-rsw"
    for body in ("thrower", "catcher"):
        for key in ("position", "velocity"):
            x, y, z = sc[body][key]
            rsw[body][key] = [z, x, y]
    path = os.path.join(TMP, "rsw.json")
    with open(path, "w") as f:
        json.dump(rsw, f)
    a, b = run_json("exchange", p21), run_json("exchange", path)
    same = all(abs(a["safety"][k]["distance"] - b["safety"][k]["distance"]) < 1e-9 * (1 + a["safety"][k]["distance"])
               for k in ("min_distance", "payload_thrower", "payload_catcher"))
    check(same, "rsw scenario: the same closest approaches as the paper-frame one")
    x, y, z = a["throw"]["thrower_dv"]
    check(np.allclose(b["throw"]["thrower_dv"], [z, x, y], atol=1e-15) and
          abs(a["throw"]["catcher_dv_norm"] - b["throw"]["catcher_dv_norm"]) < 1e-15,
          "rsw scenario: each satellite's velocity change comes out in rsw")
    # the constants in the user's frame: the relative orbit's "motion" (rsw) against the test's
    # own CW motion of the relative state after the catch (paper frame, from the events), mapped
    # to rsw = (z, x, y)
    ev, thr = a["events"], a["throw"]
    t_e, t_m = thr["t_e"], thr["t_m"]
    thr_e = st(ev["thrower_after"])
    rel_m = np.concatenate([cw(thr_e, t_m - t_e), cw_velocity(thr_e, t_m - t_e)]) - st(ev["catcher_after"])
    mo = b["after"]["relative"]["motion"]
    worst = 0.0
    for t in (t_m, t_m + 1000.0, t_m + 7.3 * T):
        th = W * t
        got = (np.array(mo["offset"]) + np.array(mo["secular"]) * th + np.array(mo["cos"]) * math.cos(th)
               + np.array(mo["sin"]) * math.sin(th))
        x, y, z = cw(rel_m, t - t_m)
        worst = max(worst, float(np.abs(got - np.array([z, x, y])).max()))
    check(mo["frame"] == "rsw" and worst < 1e-6,
          f"rsw scenario: the relative orbit's motion in rsw reproduces the CW motion ({worst:.1e} m)")
    rc, text, err = run("exchange", path)
    check(rc == 0 and "the relative orbit in the rsw frame" in text and "x radial" in text and
          "y along-track" in text and "z orbit normal" in text,
          "rsw scenario: the text prints the relative orbit per rsw axis, named by direction")
    rc, text, err = run("exchange", p21)
    check(rc == 0 and "the relative orbit in the" not in text, "paper scenario: no second form of the constants")
    rc, text, err = run("exchange", p21)
    check(rc == 0 and "safety (CW, from the throw to 10 revolutions" in text and
          "closest thrower-catcher" in text and "thrower (recoil)" in text,
          "the text report shows the safety block and each satellite's velocity change")
    # the drift in words, against the along-track change over one period of the test's own motion
    ex = run_json("exchange", p3)
    rc, text, err = run("exchange", p3)
    thr_line = next(l for l in text.splitlines() if l.strip().startswith("thrower   C ="))
    dx = cw(st(ex["events"]["thrower_after"]), T)[0] - cw(st(ex["events"]["thrower_after"]), 0.0)[0]
    words = f"thrower falls behind the reference point by {abs(dx):.4f} m per revolution" if dx < 0 else \
        f"thrower moves ahead of the reference point by {abs(dx):.4f} m per revolution"
    check(words in thr_line, f"drift in words: {words!r} in {thr_line.strip()!r}")
    check("states at the events (paper frame" in text and "payload, arriving" in text,
          "the exchange text shows the states at each event")
    # --show-revs: times also in revolutions after the epoch, angles also in degrees; JSON unchanged
    e3 = run_json("exchange", p3)
    rc, text, err = run("exchange", p3, "--show-revs")
    epoch = sc3.get("epoch", 0.0)
    want = (f"t_e = {(e3['throw']['t_e'] - epoch) / T:.4f} rev, t_m = {(e3['throw']['t_m'] - epoch) / T:.4f} rev "
            "after the epoch")
    tmin = e3["safety"]["min_distance"]["t"]
    check(rc == 0 and want in text and f"at t = {tmin:.3f} s ({(tmin - epoch) / T:.4f} rev)" in text,
          f"exchange --show-revs: {want!r} and the closest approach in revolutions")
    rc, plain, err = run("exchange", p3)
    check(" rev)" not in plain and "after the epoch" not in plain, "exchange without --show-revs: seconds only")
    check(run_json("exchange", p3, "--show-revs") == e3, "--show-revs leaves the JSON report as it is")
    pj = run_json("propagate", p3)
    rc, text, err = run("propagate", p3, "--show-revs")
    # the phases' field names in the JSON report
    orbit = pj.get("orbit", pj)
    phi = orbit["phi"]
    check(rc == 0 and f"phi = {phi:.6f} rad = {math.degrees(phi):.3f} deg" in text,
          f"propagate --show-revs: phi in degrees too ({math.degrees(phi):.3f})")
    for cmd in (["solve-drift-stop", p21], ["optimize", "min-dv", p3], ["truth", iss, "--plan", "drift-stop"]):
        rc, text, err = run(*cmd, "--show-revs")
        check(rc == 0 and " rev)" in text, f"{cmd[0]} --show-revs: times in revolutions")
    # --csv: one row per solution, the same numbers as the JSON report
    def csv_rows(*args):
        rc, out, err = run(*args, "--csv")
        lines = [l for l in out.splitlines() if not l.startswith("#")]
        head = lines[0].split(",")
        return rc, [dict(zip(head, map(float, l.split(",")))) for l in lines[1:]]
    rc, rows = csv_rows("solve-drift-stop", p21, "--roots", 2)
    js = run_json("solve-drift-stop", p21, "--roots", 2)["solutions"]
    check(rc == 0 and len(rows) == 2 and all(
        r["t_m"] == s_["t_m"] and r["dv_norm"] == s_["dv_norm"] and r["thrower_dv_norm"] == s_["thrower_dv_norm"]
        and r["min_distance"] == s_["safety"]["min_distance"]["distance"] for r, s_ in zip(rows, js)),
        "solve-drift-stop --csv: a row per root, the JSON report's numbers")
    rc, rows = csv_rows("optimize", "min-dv", p3)
    js = run_json("optimize", "min-dv", p3)["local_optima"]
    check(rc == 0 and len(rows) == len(js) and all(
        r["value"] == o["value"] and r["t_e"] == o["t_e"] and r["dv_z"] == o["dv"][2] and
        r["min_radial_cross_track"] == o["safety"]["passive"]["min_radial_cross_track"]["distance"]
        for r, o in zip(rows, js)), "optimize --csv: a row per optimum, best first, the JSON report's numbers")
    rc, rows = csv_rows("exchange", p3)
    e = run_json("exchange", p3)
    check(rc == 0 and len(rows) == 1 and rows[0]["catcher_dv_norm"] == e["throw"]["catcher_dv_norm"] and
          rows[0]["relative_A"] == e["after"]["relative"]["A"], "exchange --csv: one row, the JSON report's numbers")
    rc, out, err = run("exchange", p3, "--csv", "--json")
    check(rc == 2 and err.startswith("massx: error:"), "--csv with --json: exit 2")
    # a flight far beyond what the safety scan covers: refused at once, not scanned for minutes
    rc, out, err = run("exchange", p3, "--te", "0", "--tm", "1e10")
    check(rc == 2 and "more than the 10000 the safety block searches" in err, f"a 1e10 s flight: exit {rc}, {err.strip()[-120:]}")
    # bad horizons: exit 2 naming the option
    for bad in ("0", "-1", "nan", "1e5", "abc"):
        rc, out, err = run("exchange", p21, "--safety-revs", bad)
        check(rc == 2 and "--safety-revs" in err, f"--safety-revs {bad}: exit {rc}, {err.strip()[:90]}")
    # search.min_separation: optimize's bound, over the horizon --safety-revs sets
    def with_search(name, **search):
        d = json.loads(json.dumps(sc3))
        d["name"] = name
        d.setdefault("search", {}).update(search)
        path = os.path.join(TMP, name + ".json")
        with open(path, "w") as f:
            json.dump(d, f)
        return path
    free = run_json("optimize", "min-dv", p3)["best"]
    d_sep = 150.0
    check(free["safety"]["min_distance"]["distance"] < d_sep, "paper-3 min-dv comes closer than 150 m")
    bounded = with_search("p3-sep150", min_separation=d_sep)
    for revs in ("10", "2"):
        op = run_json("optimize", "min-dv", bounded, "--safety-revs", revs)
        b = op["best"]
        ex = run_json("exchange", bounded, "--te", repr(b["t_e"]), "--tm", repr(b["t_m"]), "--safety-revs", revs)
        check_exchange(f"3 min-dv, min_separation 150 m, {revs} revolutions", {**ex["throw"], "safety": ex["safety"]},
                       ex["events"], m3)
        got = b["safety"]["min_distance"]["distance"]
        check(abs(got - d_sep) <= 1e-6 * d_sep and "min_separation" in b["active_bounds"] and
              op["window"]["min_separation"] == d_sep and op["window"]["separation_revs"] == float(revs),
              f"min_separation 150 m over {revs} revolutions: best keeps {got:.9f} m, on the bound "
              f"{b['active_bounds']}")
        check(b["value"] >= free["value"], "the bound costs |dv|, never saves it")
        check(all(o["safety"]["min_distance"]["distance"] >= d_sep * (1 - 1e-9) for o in op["local_optima"]),
              f"every listed optimum keeps 150 m ({revs} revolutions)")
    rc, text, err = run("optimize", "min-dv", bounded)
    check(rc == 0 and "separation >= 150 m until 10 revolutions after the catch" in text and
          "(on the bound min_separation)" in text, "optimize text: the bound and that it is active")
    loose = with_search("p3-sep1", min_separation=1.0)
    lb = run_json("optimize", "min-dv", loose)["best"]
    # the same optimum to SLSQP's precision: the extra (inactive) constraint changes its path
    check(abs(lb["t_e"] - free["t_e"]) < 1e-6 and abs(lb["value"] - free["value"]) < 1e-12 * free["value"]
          and "min_separation" not in lb["active_bounds"],
          f"an inactive min_separation leaves the optimum where it was (t_e {lb['t_e']!r} vs {free['t_e']!r})")
    far = with_search("p3-sep-far", min_separation=1e6)
    rc, out, err = run("optimize", "min-dv", far)
    check(rc == 1 and "keeping the satellites at least 1000000 m apart" in out + err,
          f"an unreachable min_separation: exit {rc}, the reason says why")
    for bad in (-1.0, 0.0, "150"):
        rc, out, err = run("optimize", "min-dv", with_search("p3-sep-bad", min_separation=bad))
        check(rc == 2 and "search/min_separation" in err, f"min_separation {bad!r}: exit {rc}, {err.strip()[:100]}")
    if failures:
        print(f"{len(failures)} failed")
        return 1
    print("all passed")
    return 0


if __name__ == "__main__":
    sys.exit(main())

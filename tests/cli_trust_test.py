#!/usr/bin/env python3
"""Issue 10 through the command line: every root once, every window honoured, nothing missing
said nothing about, and warnings where the linear model stops meaning anything.

Usage: cli_trust_test.py MASSX CONFIGS_DIR. Each check runs the built binary on a scenario
(written to a temporary directory), asserts the exit code and the values it prints, and says
what it checked. The expected roots are the paper §2.1 scenario's, from a bisection on C̄1
written here (numpy-free, shares no code with massx)."""

import json
import math
import os
import subprocess
import sys
import tempfile

MASSX, CONFIGS = sys.argv[1], sys.argv[2]
TMP = tempfile.mkdtemp(prefix="massx-trust-")
# OEM CREATION_DATE is the time of writing, or SOURCE_DATE_EPOCH (reproducible-builds.org) when set
os.environ["SOURCE_DATE_EPOCH"] = "1700000000"
CREATED = "2023-11-14T22:13:20.000000"
failures = []


def run(*args):
    p = subprocess.run([MASSX, *map(str, args)], capture_output=True, text=True, timeout=300)
    return p.returncode, p.stdout, p.stderr


def run_json(*args, code=0):
    rc, out, err = run(*args, "--json")
    check(rc == code, f"{' '.join(map(str, args))}: exit {rc}, expected {code}; {err.strip()}")
    return json.loads(out), err


def check(cond, what):
    if not cond:
        failures.append(what)
        print("FAIL:", what)


def scenario(name, edit, base="paper-2.1.json"):
    with open(os.path.join(CONFIGS, base)) as f:
        d = json.load(f)
    edit(d)
    path = os.path.join(TMP, name + ".json")
    with open(path, "w") as f:
        json.dump(d, f)
    return path


# --- an independent reference for paper 2.1: C̄1(u) from the paper's eq. (12) with k = 1/20 ---
K, C1, X0, Z0, W = 1 / 20, 10.0, 242.0, 62.0, 0.0011


def eq12(s):
    return C1 * (8 * math.sin(s) - 6 * s * math.cos(s)) + K * (K + 2) / (K + 1) ** 2 * (
        X0 * math.cos(s) - 2 * Z0 * math.sin(s))


def reference_roots(t_hi, t_lo=0.0):
    """Catch times (s) of paper 2.1 with flight in [t_lo, t_hi], by a dense scan and bisection."""
    out, n = [], 200000
    s_lo, s_hi = W * t_lo / 2, W * t_hi / 2
    a = s_lo if s_lo > 0 else 1e-9
    fa = eq12(a)
    for j in range(1, n + 1):
        b = s_lo + (s_hi - s_lo) * j / n
        fb = eq12(b)
        if (fa < 0) != (fb < 0):
            lo, hi = a, b
            for _ in range(100):
                m = 0.5 * (lo + hi)
                if (eq12(m) < 0) == (eq12(lo) < 0):
                    lo = m
                else:
                    hi = m
            out.append(2 * 0.5 * (lo + hi) / W)
        a, fa = b, fb
    return out


def t_ms(d):
    return [s["t_m"] for s in d["solutions"]]


def same_roots(got, want, what, tol=1e-6):
    check(len(got) == len(want), f"{what}: {len(got)} roots {got}, expected {len(want)} {want}")
    for g, w in zip(got, want):
        check(abs(g - w) <= tol * max(1, w), f"{what}: root {g} differs from {w}")
    check(all(b > a for a, b in zip(got, got[1:])), f"{what}: roots not strictly increasing: {got}")


P21 = os.path.join(CONFIGS, "paper-2.1.json")
per = 2 * math.pi / W
ref = reference_roots(100 * per)

# 1. Roots repeated, roots missed.
d, _ = run_json("solve-drift-stop", P21, "--roots", 4)
window = d["window"]["flight_time"]
same_roots(t_ms(d), [t for t in ref if t <= window[1]], "paper-2.1 --roots 4 (scenario window)")
check(d["requested"] == 4 and d["found"] == 2, f"paper-2.1 --roots 4: found/requested {d['found']}/{d['requested']}")
rc, out, _ = run("solve-drift-stop", P21, "--roots", 4)
check(rc == 0 and "found 2 of the 4 roots requested" in out, "text says that 2 of 4 roots were found")
rc, out, _ = run("solve-drift-stop", P21)
check(rc == 0 and "found 2 of the 3 roots requested" in out, "default --roots 3 says 2 of 3 were found")

nosearch = scenario("p21-nosearch", lambda d: d.pop("search"))
for n in range(1, 9):
    d, _ = run_json("solve-drift-stop", nosearch, "--roots", n)
    same_roots(t_ms(d), ref[:n], f"paper-2.1 without a window, --roots {n}")
    check(d["found"] == n and d["window"]["open_ended"], f"--roots {n}: found {d['found']}, open-ended")
    last = d["solutions"][-1]["flight_time"]
    check(d["window"]["flight_time"][1] >= last and d["window"]["flight_time"][1] - last <= per,
          f"--roots {n}: the echoed window {d['window']['flight_time']} ends in the period of the last root")
d, _ = run_json("solve-drift-stop", P21, "--roots", 4, "--window", 40000)
same_roots(t_ms(d), [t for t in ref if t <= 40000][:4], "paper-2.1 --roots 4 --window 40000")
check(abs(t_ms(d)[3] - 25552.605) < 1e-3, f"--window 40000: fourth root {t_ms(d)[3:]} is 25552.605")
check(d["window"]["flight_time"] == [0, 40000] and d["window"]["flight_time_source"][1] == "--window",
      f"--window 40000 echoed as {d['window']}")

# 2. The whole search block: both flight-time bounds and the speed limit.
# paper-3.3's throw at t_e = 925 s has a drift-stopping flight of 99.39 s
lo300 = scenario("p33-lo300", lambda d: d.update(search={"flight_time": [300, 5700]}), "paper-3.3.json")
d, _ = run_json("solve-drift-stop", lo300, code=1)
check(d["window"]["flight_time"] == [300, 5700], f"flight_time [300, 5700] echoed as {d['window']['flight_time']}")
check(all(s["flight_time"] >= 300 for s in d["solutions"]), "no root below the window's lower bound")
lo0 = scenario("p33-lo0", lambda d: d.update(search={"flight_time": [0, 5700]}), "paper-3.3.json")
d0, _ = run_json("solve-drift-stop", lo0, "--roots", 8)
check(any(s["flight_time"] < 300 for s in d0["solutions"]),
      "control: the same throw with the window from 0 has a root below 300 s")
check(abs(d0["solutions"][0]["flight_time"] - 99.388) < 1e-3 if d0["solutions"] else False,
      "control: that root is the 99.388 s flight")
# a window that starts at a root and one that ends at a root include it
first = ref[0]
for name, ft in (("edge-lo", [first, first + 3000]), ("edge-hi", [100, first])):
    path = scenario("p21-" + name, lambda d, ft=ft: d.update(search={"flight_time": ft}))
    d, _ = run_json("solve-drift-stop", path, "--roots", 1)
    same_roots(t_ms(d), [first], f"a root at the window's {name[5:]} end ({ft})", tol=1e-9)
    if d["solutions"]:
        check(ft[0] <= d["solutions"][0]["flight_time"] <= ft[1], f"{name}: root inside {ft}")
# window starting mid-way: the roots of [9000, 40000] are the reference's there
mid = scenario("p21-mid", lambda d: d.update(search={"flight_time": [9000, 40000]}))
dmid, _ = run_json("solve-drift-stop", mid, "--roots", 8)
same_roots(t_ms(dmid), [t for t in ref if 9000 <= t <= 40000], "window [9000, 40000]")
# speed limit: 1.0 m/s keeps the first root (0.848 m/s) and drops the second (1.424 m/s)
vmax = scenario("p21-vmax", lambda d: d.update(search={"flight_time": [0, 17135.95992867], "max_throw_speed": 1.0}))
d, _ = run_json("solve-drift-stop", vmax, "--roots", 3)
same_roots(t_ms(d), ref[:1], "max_throw_speed 1.0")
check(d["rejected_speed"] == 1 and d["window"]["max_throw_speed"] == 1.0,
      f"max_throw_speed 1.0: rejected_speed {d['rejected_speed']}, window {d['window']}")
check(all(s["dv_norm"] <= 1.0 for s in d["solutions"]), "every root within the speed limit")
rc, out, _ = run("solve-drift-stop", vmax)
check("1 root dropped: |dv| above max_throw_speed" in out, "text says a root was dropped for speed")
slow = scenario("p21-slow", lambda d: d.update(search={"flight_time": [0, 17135.95992867], "max_throw_speed": 0.5}))
rc, out, err = run("solve-drift-stop", slow)
check(rc == 1 and "max_throw_speed = 0.5 m/s (2 faster roots dropped; the slowest needs |dv| = " in out and
      "max_throw_speed = 0.5" not in err,
      f"speed limit 0.5: exit {rc}, the reason once, in the report: {out.strip()} | {err.strip()}")
# the error budget's drift-stop plan and the sweep take the same window
rc, out, err = run("error-budget", lo300, "--plan", "drift-stop")
check(rc == 1 and "[300, 5700]" in err, f"error-budget --plan drift-stop honours flight_time.lo: {rc} {err.strip()}")
grid = os.path.join(TMP, "grid.json")
with open(grid, "w") as f:
    json.dump({"base": mid, "command": ["solve-drift-stop"],
               "axes": [{"pointer": "/payload/mass", "values": [1]}]}, f)
rows = os.path.join(TMP, "rows.jsonl")
rc, _, err = run("sweep", grid, "--out", rows)
with open(rows) as f:
    row = json.loads(f.readline())
check(row["status"] == "ok" and abs(row["results"]["t_m"] - t_ms(dmid)[0]) <= 1e-9 * t_ms(dmid)[0],
      f"the sweep's first root in [9000, 40000] is the CLI's: {row}")

# 3. A failed --both-closed echoes the window it would have searched.
d, _ = run_json("solve-drift-stop", P21, "--both-closed", code=1)
check(d["status"] == "system_drifts" and d["window"]["flight_time"] == [0, 17135.95992867],
      f"--both-closed refused: window {d['window']}")
rc, out, _ = run("solve-drift-stop", P21, "--both-closed")
check("[0.000, 17135.960] s" in out and "0.000 s of the throw" not in out, "text echoes the real window")

# 4. Monte Carlo without an error source warns; with one it does not.
P3 = os.path.join(CONFIGS, "paper-3.json")
d, err = run_json("error-budget", P3, "--te", 1806, "--tm", 2424, "--samples", 1000)
check([w["quantity"] for w in d["warnings"]] == ["monte_carlo_error_sources"],
      f"error-budget without error sources: warnings {d['warnings']}")
check("warning: the Monte Carlo has no error source" in err, f"stderr warns: {err.strip()}")
d, err = run_json("error-budget", P21, "--plan", "drift-stop", "--samples", 1000)
check(d["warnings"] == [] and "warning" not in err, f"paper-2.1 with errors: no warning {d['warnings']}")

# 5. The linear model's limits: 0.1 kg payload, 200/150 kg satellites at 500 km altitude.
leo = os.path.join(TMP, "leo.json")
with open(leo, "w") as f:
    json.dump({"name": "leo", "orbit": {"radius": 6878137.0},
               "thrower": {"mass": 200, "position": [300, 50, 40], "velocity": [0.02, 0.01, -0.03]},
               "catcher": {"mass": 150}, "payload": {"mass": 0.1}, "throw": {"t_e": 0, "t_m": 8000}}, f)
d, err = run_json("solve-drift-stop", leo, "--window", 100000, "--roots", 1)
d_leo_tm = d["solutions"][0]["t_m"]
q = {w["quantity"]: w for w in d["warnings"]}
r_orbit, v_orbit = 6878137.0, math.sqrt(3.986004418e14 / 6878137.0)
# the flight is near the singular one (|dv| 624 m/s for 300 m): ill-conditioned as well (issue 25 item 11)
check(set(q) == {"max_distance_from_reference", "throw_speed", "ill_conditioned_throw"}, f"leo: warnings {list(q)}")
if "throw_speed" in q:
    check(abs(q["throw_speed"]["value"] - d["solutions"][0]["dv_norm"]) < 1e-9
          and abs(q["throw_speed"]["threshold"] - 0.01 * v_orbit) < 1e-6, f"throw speed warning {q['throw_speed']}")
if "max_distance_from_reference" in q:
    check(abs(q["max_distance_from_reference"]["threshold"] - 0.01 * r_orbit) < 1e-6,
          f"distance threshold {q['max_distance_from_reference']}")
check(err.count("warning: root 1:") == 3, f"leo: three warning lines on stderr: {err}")
# paper-2.1's second root (2.45 revolutions, near the second singular flight) is ill-conditioned
d, err = run_json("solve-drift-stop", P21)
check([w["quantity"] for w in d["warnings"]] == ["ill_conditioned_throw"]
      and d["warnings"][0]["message"].startswith("root 2: the throw is ill-conditioned")
      and err.count("warning:") == 1, f"solve-drift-stop paper-2.1: only root 2's conditioning, got {d['warnings']}")
for cmd in (["exchange", P21], ["optimize", "min-dv", P3],
            ["error-budget", P21, "--plan", "drift-stop"]):
    d, err = run_json(*cmd)
    check(d["warnings"] == [] and "warning" not in err, f"{' '.join(cmd)}: no warning expected, got {d['warnings']}")
# the sweep carries the same warnings in its rows
with open(grid, "w") as f:
    json.dump({"base": leo, "command": ["exchange"],
               "axes": [{"pointer": "/throw/t_m", "values": [d_leo_tm]}]}, f)
rows2 = os.path.join(TMP, "rows2.jsonl")
rc, _, err = run("sweep", grid, "--out", rows2)
with open(rows2) as f:
    row = json.loads(f.readline())
check({w["quantity"] for w in row.get("warnings", [])} == {"max_distance_from_reference", "throw_speed",
                                                          "ill_conditioned_throw"},
      f"sweep row warnings: {row}")
# deg/s mean motion: a warning naming the value (0.0667 deg/s is a 5400 s period)
degs = scenario("p21-degs", lambda d: (d.update(orbit={"mean_motion": 0.0667}), d.pop("search")))
d, err = run_json("exchange", degs)
check(any(w["quantity"] == "mean_motion" and "looks like degrees per second" in w["message"]
          and w["value"] == 0.0667 for w in d["warnings"]), f"deg/s hint: {d['warnings']}")

# 6. truth: OEM and trajectory files, epoch_utc
ISS = os.path.join(CONFIGS, "paper-2.1-iss.json")
with open(ISS) as f:
    iss = json.load(f)
iss["epoch_utc"] = "2026-12-13T10:00:00Z"
iss_path = os.path.join(TMP, "iss.json")
with open(iss_path, "w") as f:
    json.dump(iss, f)
oem, csv = os.path.join(TMP, "t.oem"), os.path.join(TMP, "t.csv")
rc, out, err = run("truth", iss_path, "--plan", "drift-stop", "--revs", 2, "--oem", oem, "--trajectory", csv)
check(rc == 0 and "MISSED" in out, f"truth on paper-2.1-iss: {rc} {err.strip()}")
def check_oem(path, created, bodies, radius_km, what):
    """The file against CCSDS 502.0-B-2's KVN layout; returns {body: [(epoch, [x, y, z, vx, vy, vz])]}."""
    with open(path) as f:
        text = f.read()
    check(text.startswith(f"CCSDS_OEM_VERS = 2.0\nCREATION_DATE = {created}\n"), f"{what}: OEM header")
    segs = text.split("META_START")[1:]
    names = [s.split("OBJECT_NAME = ")[1].split("\n")[0] for s in segs]
    check([n for k, n in enumerate(names) if k == 0 or names[k - 1] != n] == bodies,
          f"{what}: each body's segments together, in order: {names}")
    out = {}
    for seg in segs:
        meta, data = seg.split("META_STOP")
        check("REF_FRAME = EME2000" in meta and "CENTER_NAME = EARTH" in meta and "TIME_SYSTEM = UTC" in meta,
              f"{what}: OEM meta")
        lines = [l.split() for l in data.strip().splitlines()]
        times = [l[0] for l in lines]
        check(times == sorted(times) and len(set(times)) == len(times), f"{what}: OEM epochs strictly increasing")
        check(f"START_TIME = {times[0]}" in meta and f"STOP_TIME = {times[-1]}" in meta, f"{what}: OEM start/stop")
        r = math.sqrt(sum(float(x) ** 2 for x in lines[0][1:4]))
        check(abs(r - radius_km) < 30.0, f"{what}: OEM positions in km: |r| = {r}")  # J2: +-10 km
        # a body's epochs, the later segment's state where two share one (an impulse)
        body = seg.split("OBJECT_NAME = ")[1].split("\n")[0]
        out.setdefault(body, {}).update({l[0]: [float(x) for x in l[1:]] for l in lines})
    for body in out:
        out[body] = sorted(out[body].items())
    return segs, out


# one segment per body, and a new one at each impulse: the thrower's recoil, the payload's launch
# and catch, the catcher's merge. The CW plan misses by 10 m in truth: no merge, the payload flies
# on (issue 23); the retargeted plan is caught
segments, _ = check_oem(oem, CREATED, ["thrower", "catcher", "payload"], 6906.385, "truth")
check([s.split("OBJECT_NAME = ")[1].split("\n")[0] for s in segments] == ["thrower", "catcher", "payload"],
      "truth OEM of a missed plan: no segment at the catch, nobody merges (the throw is at the epoch)")
rc, out, err = run("truth", iss_path, "--plan", "drift-stop", "--revs", 2, "--retarget", "--oem", oem)
check(rc == 0, f"truth --retarget --oem: exit {rc} {err}")
segments, _ = check_oem(oem, CREATED, ["thrower", "catcher", "payload"], 6906.385, "truth")
check([s.split("OBJECT_NAME = ")[1].split("\n")[0] for s in segments] == ["thrower", "catcher", "catcher", "payload", "payload"],
      "truth --retarget OEM: a new segment at the catch for the catcher and the payload (the throw is at the epoch)")
oem_rules = os.path.join(os.path.dirname(os.path.abspath(__file__)), "oem_rules.py")
rules = subprocess.run([sys.executable, oem_rules, oem], capture_output=True, text=True)
check(rules.returncode == 0 and "WARN W04" not in rules.stdout,
      f"truth OEM against Orekit's reader rules (tests/oem_rules.py): {rules.stdout[-2000:]}")
check(segments[0].split("START_TIME = ")[1].startswith("2026-12-13T10:00:00.000000"), "OEM epoch from epoch_utc")
with open(csv) as f:
    rows = [l for l in f if not l.startswith("#")]
check(rows[0].strip() == "t,body,x,y,z,vx,vy,vz" and any(",relative," in l for l in rows), "truth trajectory CSV")
# a campaign's OEM: the truth reshape and the keep; the payload rides with its holder between flights
for cfg, radius in (("campaign-reshape-iss.json", 6906.385), ("campaign-keep.json", 6878.136)):
    coem = os.path.join(TMP, cfg + ".oem")
    d, _ = run_json("campaign", os.path.join(CONFIGS, cfg), "--oem", coem)
    _, seg = check_oem(coem, CREATED, ["thrower", "catcher", "payload"], radius, cfg)
    rules = subprocess.run([sys.executable, oem_rules, coem], capture_output=True, text=True)
    check(rules.returncode == 0 and "WARN W04" not in rules.stdout,
          f"{cfg}: OEM against Orekit's reader rules (tests/oem_rules.py): {rules.stdout[-2000:]}")
    # (at the thrower's position: the reshape throws at the epoch, and the sample there is just after it)
    check(seg["payload"][0][1][:3] == seg["thrower"][0][1][:3], f"{cfg}: the payload starts at the thrower")
    n = len(seg["thrower"])
    check(len(seg["payload"]) == n == len(seg["catcher"]), f"{cfg}: one sample per body at each time")
    aboard = sum(1 for k in range(n) if seg["payload"][k][1] in (seg["thrower"][k][1], seg["catcher"][k][1]))
    check(aboard > n // 2, f"{cfg}: the payload is aboard a satellite most of the time ({aboard} of {n})")
    check(len(d["sequence"]) >= 2, f"{cfg}: exchanges")

# --oem-version 1.0: one file per body, to GMAT's reader rules (tests/oem_gmat_rules.py), the same
# states as the 2.0 file; the 2.0 file breaks GMAT's rules (its version), which shows they can fail
gmat_rules = os.path.join(os.path.dirname(os.path.abspath(__file__)), "oem_gmat_rules.py")


def gmat_check(path, what):
    r = subprocess.run([sys.executable, gmat_rules, path], capture_output=True, text=True)
    check(r.returncode == 0 and "WARN" not in r.stdout,
          f"{what}: OEM 1.0 against GMAT's reader rules (tests/oem_gmat_rules.py): {r.stdout[-2000:]}")


def data_lines(text):
    return [l for l in text.splitlines() if l[:1].isdigit() and len(l.split()) == 7]


r = subprocess.run([sys.executable, gmat_rules, oem], capture_output=True, text=True)
check(r.returncode == 1 and "FAIL G01" in r.stdout and "FAIL G16" in r.stdout,
      f"the 2.0 file fails GMAT's rules on its version and its three objects: {r.stdout[-1500:]}")
for args, what in (((iss_path, "--plan", "drift-stop", "--revs", 2, "--retarget"), "truth"),
                   ((os.path.join(CONFIGS, "campaign-keep.json"),), "campaign keep")):
    cmd = "truth" if what == "truth" else "campaign"
    v2, v1 = os.path.join(TMP, "g2.oem"), os.path.join(TMP, "g1.oem")
    rc2, _, err2 = run(cmd, *args, "--oem", v2)
    rc1, _, err1 = run(cmd, *args, "--oem", v1, "--oem-version", "1.0")
    check(rc1 == rc2 == 0, f"{what} --oem-version 1.0: {rc1} {err1.strip()} / {rc2} {err2.strip()}")
    check(not os.path.exists(v1), f"{what} --oem-version 1.0 writes no FILE itself, one per body")
    with open(v2) as f:
        text2 = f.read()
    rows1 = []
    for body in ("thrower", "catcher", "payload"):
        path = os.path.join(TMP, f"g1-{body}.oem")
        check(os.path.exists(path), f"{what}: {path} written")
        if not os.path.exists(path):
            continue
        gmat_check(path, f"{what} {body}")
        with open(path) as f:
            text1 = f.read()
        check(text1.startswith(f"CCSDS_OEM_VERS = 1.0\nCREATION_DATE = {CREATED}\nORIGINATOR = massx\n"),
              f"{what} {body}: 1.0 header")
        check(set(l.split("= ")[1] for l in text1.splitlines() if l.startswith("OBJECT_NAME")) == {body},
              f"{what} {body}: only {body} in its file")
        rows1 += data_lines(text1)
    check(rows1 == data_lines(text2), f"{what}: the 1.0 files hold the 2.0 file's data lines, body by body")
rc, out, err = run("truth", iss_path, "--plan", "drift-stop", "--oem", oem, "--oem-version", "3.0")
check(rc == 2 and "--oem-version" in err, f"--oem-version 3.0: {rc} {err.strip()}")
env = dict(os.environ, SOURCE_DATE_EPOCH="yesterday")
p = subprocess.run([MASSX, "truth", iss_path, "--plan", "drift-stop", "--oem", os.path.join(TMP, "sde.oem")],
                   capture_output=True, text=True, env=env)
check(p.returncode == 2 and "SOURCE_DATE_EPOCH" in p.stderr and "yesterday" in p.stderr,
      f"a bad SOURCE_DATE_EPOCH: {p.returncode} {p.stderr.strip()}")

rc, out, err = run("campaign", os.path.join(CONFIGS, "campaign-reshape.json"), "--oem", os.path.join(TMP, "x.oem"))
check(rc == 2 and "--oem" in err and "truth" in err and not os.path.exists(os.path.join(TMP, "x.oem")),
      f"campaign --oem in CW: {rc} {err.strip()}")
bad_utc = scenario("iss-bad-utc", lambda d: d.update(epoch_utc="2026-02-30T00:00:00Z"), "paper-2.1-iss.json")
rc, out, err = run("truth", bad_utc)
check(rc == 2 and "/epoch_utc" in err and "2026-02-30" in err, f"bad epoch_utc: {rc} {err.strip()}")

# CLI messages: every error starts "massx: error:", a misspelled subcommand gets the nearest one,
# a frame in the wrong case gets the right one
rc, out, err = run("propogate", os.path.join(CONFIGS, "paper-3.json"))
check(rc == 2 and err.startswith("massx: error: ") and "did you mean propagate?" in err,
      f"misspelled subcommand: {rc} {err.strip()}")
rc, out, err = run("exchange", os.path.join(CONFIGS, "paper-3.json"), "--te", "x")
check(rc == 2 and err.startswith("massx: error: --te"), f"CLI11's error: {rc} {err.strip()}")
upper = scenario("p21-upper-frame", lambda d: d.update(frame="RSW"))
rc, out, err = run("exchange", upper)
check(rc == 2 and err.startswith("massx: error: ") and 'did you mean "rsw"?' in err,
      f"frame in capitals: {rc} {err.strip()}")

print(f"{len(failures)} failed" if failures else "all checks passed")
sys.exit(1 if failures else 0)

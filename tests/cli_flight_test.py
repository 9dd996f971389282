#!/usr/bin/env python3
"""Issue 23 through the command line: every output of a plan is the plan reported.

Usage: cli_flight_test.py MASSX CONFIGS_DIR. On the paper's 2.1 plan on an ISS-like orbit (J2;
the CW plan misses by 10 m in truth) in the rsw frame:
- without and with --retarget, the OEM and the CSV differ, and each agrees with its own JSON
  report's "flight" states at t_e and t_m (1 um; the OEM prints km to 1e-9 km);
- in the retargeted OEM the payload and the catcher are within 1e-4 m at the catch epoch; in
  the missed plan's OEM they are apart after t_m and the payload flies on to the end;
- the retargeted throw fed back with --dv gives the same miss and drift (1e-9 m, m/rev), and so
  does the scenario's throw.dv;
- exchange --dv: the CW miss of a perturbed throw against an RK4 integration of the CW
  equations written here (no massx code), and the lost payload;
- bad --dv values and --dv with --plan are exit 2 with the option named;
- tests/oem_rules.py (Orekit's reader rules) on every OEM file.
Stdlib only."""

import datetime
import json
import math
import os
import subprocess
import sys
import tempfile

MASSX, CONFIGS = sys.argv[1], sys.argv[2]
HERE = os.path.dirname(os.path.abspath(__file__))
TMP = tempfile.mkdtemp(prefix="massx-flight-")
failures = []


def check(cond, what):
    print(("ok  " if cond else "FAIL") + ": " + what)
    if not cond:
        failures.append(what)


def run(*args):
    p = subprocess.run([MASSX, *map(str, args)], capture_output=True, text=True, timeout=600)
    return p.returncode, p.stdout, p.stderr


def run_json(*args):
    rc, out, err = run(*args, "--json")
    check(rc == 0, f"{' '.join(map(str, args))}: exit {rc}; {err.strip()[:300]}")
    return json.loads(out)


def dist(a, b):
    return math.sqrt(sum((x - y) ** 2 for x, y in zip(a, b)))


# the 2.1 plan on an ISS-like orbit, in the rsw frame (x radial, y along-track, z normal)
with open(os.path.join(CONFIGS, "paper-2.1-iss.json")) as f:
    sc = json.load(f)
sc["frame"] = "rsw"
sc["thrower"]["position"] = [62, 242, 67]
sc["thrower"]["velocity"] = [0.11, -0.1254, 0.11]
sc["epoch_utc"] = "2026-12-13T10:00:00Z"
UTC0 = datetime.datetime(2026, 12, 13, 10, 0, 0)
path = os.path.join(TMP, "iss-rsw.json")
with open(path, "w") as f:
    json.dump(sc, f)


def oem_segments(file):
    """[(body, [(t s, [x y z vx vy vz] in m, m/s)])] in file order."""
    with open(file) as f:
        text = f.read()
    segs = []
    for seg in text.split("META_START")[1:]:
        meta, data = seg.split("META_STOP")
        body = meta.split("OBJECT_NAME = ")[1].split("\n")[0]
        rows = []
        for line in data.strip().splitlines():
            w = line.split()
            t = (datetime.datetime.fromisoformat(w[0]) - UTC0).total_seconds()
            rows.append((t, [float(x) * 1000.0 for x in w[1:7]]))
        segs.append((body, rows))
    return segs


def oem_at(segs, body, t, which):
    """The body's OEM state at t: 'before' (the last segment holding t, its row at t) or
    'after' (the first segment starting at t, else the row at t)."""
    hits = []
    for k, (b, rows) in enumerate(segs):
        if b != body:
            continue
        for r in rows:
            if abs(r[0] - t) < 1e-6:
                hits.append((k, r[1]))
    if not hits:
        return None
    return hits[0][1] if which == "before" else hits[-1][1]


def csv_rows(file):
    rows = {}
    with open(file) as f:
        for line in f:
            if line.startswith("#") or line.startswith("t,"):
                continue
            w = line.strip().split(",")
            rows.setdefault(w[1], []).append((float(w[0]), [float(x) for x in w[2:8]]))
    return rows


def csv_at(rows, body, t):
    for tt, s in rows.get(body, []):
        if abs(tt - t) < 1e-6:
            return s
    return None


def oem_rules(file, what):
    r = subprocess.run([sys.executable, os.path.join(HERE, "oem_rules.py"), file], capture_output=True, text=True)
    check(r.returncode == 0 and "WARN W04" not in r.stdout,
          f"{what}: Orekit's OEM reader rules" + ("" if r.returncode == 0 else ": " + r.stdout[-500:]))


reports, files = {}, {}
for name, extra in (("plan", []), ("retargeted", ["--retarget"])):
    oem, csv = os.path.join(TMP, name + ".oem"), os.path.join(TMP, name + ".csv")
    reports[name] = run_json("truth", path, "--plan", "drift-stop", *extra, "--oem", oem, "--trajectory", csv)
    files[name] = (oem, csv)
    oem_rules(oem, name)

with open(files["plan"][0]) as a, open(files["retargeted"][0]) as b:
    check(a.read() != b.read(), "the OEM with and without --retarget differ")
with open(files["plan"][1]) as a, open(files["retargeted"][1]) as b:
    check(a.read() != b.read(), "the CSV with and without --retarget differ")

plan, rt = reports["plan"], reports["retargeted"]
check(plan["flight"]["plan"] == "plan" and rt["flight"]["plan"] == "retargeted", "the flight block names its plan")
check(rt["flight"]["t_m"] == rt["retarget"]["t_m"] and rt["flight"]["dv"] == rt["retarget"]["dv"],
      "the retargeted flight is the retarget's t_m and dv")
check(plan["truth"]["captured"] is False and plan["truth"]["payload"] == "lost"
      and plan["flight"]["payload"] == "lost", f"the CW plan misses by {plan['truth']['miss_norm']:.3f} m: lost")
check(rt["flight"]["payload"] == "caught", "the retargeted plan is caught")

# each file agrees with its report at t_e and t_m, every body, before and after each event
for name, rep in reports.items():
    segs, rows = oem_segments(files[name][0]), csv_rows(files[name][1])
    worst_oem = worst_csv = 0.0
    for ev in rep["flight"]["events"]:
        t = ev["t"]
        for body, st in ev["states"].items():
            for which in ("before", "after"):
                if which == "before" and t == sc.get("epoch", 0) and st["before"] != st["after"]:
                    continue  # an impulse at the epoch: the body's first row is the state after it
                got = oem_at(segs, body, t, which)
                check(got is not None, f"{name}: OEM has {body} at t = {t}")
                if got is None:
                    continue
                want = st[which]["inertial"]
                worst_oem = max(worst_oem, dist(got[:3], want[:3]))
                check(dist(got[:3], want[:3]) < 1e-6 and dist(got[3:], want[3:]) < 1e-9 * 1000,
                      f"{name}: OEM {body} {which} {ev['event']} at t = {t}: {dist(got[:3], want[:3]):.2e} m")
            # the CSV: CW coordinates in the scenario's frame, the state after the event, bodies
            # while they fly on their own
            free_after = not (body == "payload" and ev["event"] == "catch" and ev["happened"])
            got = csv_at(rows, body, t)
            if body == "payload" and ev["event"] == "catch" and ev["happened"]:
                want = st["before"]["cw"]  # the payload's last row is its arrival
            else:
                want = st["after"]["cw"]
            check(got is not None, f"{name}: CSV has {body} at t = {t}")
            if got is not None:
                worst_csv = max(worst_csv, dist(got[:3], want[:3]))
                check(dist(got[:3], want[:3]) < 1e-6 and dist(got[3:], want[3:]) < 1e-9,
                      f"{name}: CSV {body} at {ev['event']} t = {t}: {dist(got[:3], want[:3]):.2e} m")
    print(f"   {name}: worst |OEM - report| {worst_oem:.2e} m, |CSV - report| {worst_csv:.2e} m")

# the retargeted OEM: the payload merges with the catcher at the catch epoch
segs = oem_segments(files["retargeted"][0])
tm = rt["flight"]["t_m"]
p, c = oem_at(segs, "payload", tm, "before"), oem_at(segs, "catcher", tm, "before")
check(p is not None and c is not None and dist(p[:3], c[:3]) < 1e-4,
      f"retargeted OEM: payload - catcher at t_m = {dist(p[:3], c[:3]) if p and c else None} m")
pa, ca = oem_at(segs, "payload", tm, "after"), oem_at(segs, "catcher", tm, "after")
check(pa == ca, "retargeted OEM: after the catch the payload is aboard the catcher")

# the missed plan's OEM: the payload flies past the catcher and on, apart from it
segs = oem_segments(files["plan"][0])
tm = plan["flight"]["t_m"]
payload = [r for b, rows in segs if b == "payload" for r in rows if r[0] > tm]
catcher = {round(r[0], 6): r[1] for b, rows in segs if b == "catcher" for r in rows}
apart = [dist(s[:3], catcher[round(t, 6)][:3]) for t, s in payload if round(t, 6) in catcher]
check(len(apart) > 100 and min(apart) > 1.0,
      f"missed OEM: the payload is apart from the catcher after t_m ({len(apart)} rows, closest "
      f"{min(apart) if apart else None} m)")
check(len([b for b, _ in segs if b == "catcher"]) == 1, "missed OEM: the catcher has no impulse (one segment)")
rows = csv_rows(files["plan"][1])
check(max(t for t, _ in rows["payload"]) > tm + 1000, "missed CSV: the payload's rows go on after t_m")

# --dv: the retargeted throw flown as given reproduces its miss and drift
r = rt["retarget"]
given = run_json("truth", path, "--te", repr(r["t_e"]), "--tm", repr(r["t_m"]), "--dv", *map(repr, r["dv"]))
check(given["plan"]["aimed"] is False and given["plan"]["dv"] == r["dv"], "--dv: the plan is the throw given")
check(abs(given["truth"]["miss_norm"] - r["miss_norm"]) < 1e-9,
      f"--dv round trip: miss {given['truth']['miss_norm']} vs retarget's {r['miss_norm']}")
check(abs(given["truth"]["drift_per_rev"] - r["drift_per_rev"]) < 1e-9,
      f"--dv round trip: drift {given['truth']['drift_per_rev']} vs retarget's {r['drift_per_rev']}")
check(given["flight"]["events"] == rt["flight"]["events"],
      "--dv round trip: every body's state at both events is the retargeted flight's")
# the scenario's throw.dv is the same throw
sc2 = dict(sc, throw={"t_e": r["t_e"], "t_m": r["t_m"], "dv": r["dv"]})
path2 = os.path.join(TMP, "given.json")
with open(path2, "w") as f:
    json.dump(sc2, f)
from_file = run_json("truth", path2)
check(from_file["truth"] == given["truth"] and from_file["flight"] == given["flight"],
      "throw.dv in the scenario flies the same throw as --dv")

# exchange --dv in CW: a throw 1 cm/s off the aimed one, against RK4 of the CW equations
ex = run_json("exchange", os.path.join(CONFIGS, "paper-2.1.json"))
dv_aimed = ex["throw"]["dv"]
off = [dv_aimed[0] + 0.01, dv_aimed[1], dv_aimed[2]]
exg = run_json("exchange", os.path.join(CONFIGS, "paper-2.1.json"), "--dv", *map(repr, off))
w = 0.0011
t_e, t_m = ex["throw"]["t_e"], ex["throw"]["t_m"]
ev = {e["event"]: e for e in ex["events"]} if isinstance(ex["events"], list) else ex["events"]


def cw_rk4(s, tau, n=20000):
    def f(y):
        x, yy, z, vx, vy, vz = y
        return [vx, vy, vz, -2 * w * vz, -w * w * yy, 2 * w * vx + 3 * w * w * z]
    h = tau / n
    for _ in range(n):
        k1 = f(s)
        k2 = f([a + 0.5 * h * b for a, b in zip(s, k1)])
        k3 = f([a + 0.5 * h * b for a, b in zip(s, k2)])
        k4 = f([a + h * b for a, b in zip(s, k3)])
        s = [a + h / 6 * (b + 2 * c + 2 * d + e) for a, b, c, d, e in zip(s, k1, k2, k3, k4)]
    return s


with open(os.path.join(CONFIGS, "paper-2.1.json")) as f:
    p21 = json.load(f)
thrower0 = p21["thrower"]["position"] + p21["thrower"]["velocity"]
at_te = cw_rk4(thrower0, t_e - p21.get("epoch", 0)) if t_e > p21.get("epoch", 0) else thrower0
release = at_te[:3] + [at_te[3] + off[0], at_te[4] + off[1], at_te[5] + off[2]]
arrival = cw_rk4(release, t_m - t_e)
miss_ref = math.sqrt(sum(a * a for a in arrival[:3]))  # the catcher rests at the origin
check(exg["throw"]["aimed"] is False and abs(exg["throw"]["miss_norm"] - miss_ref) < 1e-6,
      f"exchange --dv: CW miss {exg['throw']['miss_norm']} m vs RK4 {miss_ref} m")
check(exg["throw"]["captured"] is False and exg["throw"]["payload"] == "lost",
      "exchange --dv: a throw that misses by more than the capture radius loses the payload")
check(exg["after"]["catcher"]["C"] == [0, 0, 0, 0, 0, 0] or all(abs(x) < 1e-12 for x in exg["after"]["catcher"]["C"]),
      "exchange --dv: the catcher keeps its orbit (at rest) when the payload is lost")
exa = run_json("exchange", os.path.join(CONFIGS, "paper-2.1.json"), "--dv", *map(repr, dv_aimed))
check(exa["throw"]["captured"] is True and exa["throw"]["miss_norm"] < 1e-6 and
      all(abs(a - b) < 1e-9 for a, b in zip(exa["after"]["relative"]["C"], ex["after"]["relative"]["C"])),
      f"exchange --dv with the aimed dv: caught, miss {exa['throw']['miss_norm']}, the same orbits after")

# bad input: exit 2, the option named, nothing written
for args, what in ((["--plan", "drift-stop", "--dv", 1, 2, 3], "--plan"),
                   (["--te", 0, "--tm", 100, "--dv", 1, 2], "--dv"),
                   (["--te", 0, "--tm", 100, "--dv", 1, "nan", 3], "--dv"),
                   (["--te", 0, "--tm", 100, "--dv", 1, 2, 1e5], "--dv")):
    out = os.path.join(TMP, "bad.oem")
    rc, _, err = run("truth", path, *args, "--oem", out)
    check(rc == 2 and what in err and not os.path.exists(out), f"truth {args}: exit {rc}, {err.strip()[:120]}")
for bad in ([1, 2], [1, 2, "x"], [1, 2, 1e5]):
    sc3 = dict(sc, throw={"t_e": 0, "t_m": 100, "dv": bad})
    p3 = os.path.join(TMP, "bad.json")
    with open(p3, "w") as f:
        json.dump(sc3, f)
    rc, _, err = run("truth", p3)
    check(rc == 2 and "/throw/dv" in err, f"throw.dv = {bad}: exit {rc}, {err.strip()[:120]}")

print(f"{len(failures)} failed" if failures else "all passed")
sys.exit(1 if failures else 0)

#!/usr/bin/env python3
"""The keep report (issue 25 item 2): the verdict agrees with the list, each violation names its
face and excess, a failing keep says what to change, and the exit codes.

Usage: cli_keep_test.py MASSX ROOT. The violations are found again by this script from the
trajectory CSV (`--trajectory`) and the box of the scenario: runs of samples outside, the face of
the largest excess, its size; the verdict's count, total and worst are compared with them, not
with massx's own list alone.
"""
import csv
import json
import os
import re
import tempfile

from cli_util import MASSX, ROOT, check, failures, finish, run  # noqa: E402



def box_of(s):
    """The box as the README defines it: a number is symmetric, a pair is [lo, hi]."""
    out = {}
    for axis in ("along_track", "cross_track", "radial"):
        v = s["campaign"]["box"][axis]
        out[axis] = (-v, v) if isinstance(v, (int, float)) else tuple(v)
    return out


def violations_from(csv_path, box):
    """Runs of samples outside the box, each with the face and size of its largest excess."""
    runs, open_run = [], None
    with open(csv_path) as f:
        for row in csv.reader(f):
            if not row or row[0].startswith("#") or row[0] == "t":
                continue
            t, x = float(row[0]), dict(zip(("along_track", "cross_track", "radial"), map(float, row[1:4])))
            worst, face = 0.0, ""
            for axis, (lo, hi) in box.items():
                if lo - x[axis] > worst:
                    worst, face = lo - x[axis], "-" + axis
                if x[axis] - hi > worst:
                    worst, face = x[axis] - hi, "+" + axis
            if worst <= 0.0:
                open_run = None
                continue
            if open_run is None:
                open_run = {"t_start": t, "worst": 0.0, "face": ""}
                runs.append(open_run)
            open_run["t_end"] = t
            if worst > open_run["worst"]:
                open_run["worst"], open_run["face"] = worst, face
    return runs


keep_cfg = os.path.join(ROOT, "configs", "campaign-keep.json")
small = os.path.join(ROOT, "tests", "data", "campaign_keep_small_box.json")
base = json.load(open(keep_cfg))
FACE = r"[+-](along-track|cross-track|radial)"

with tempfile.TemporaryDirectory() as d:
    # a keep with violations: the first screen counts what the list lists
    traj = os.path.join(d, "small.csv")
    c = run("campaign", small, "--trajectory", traj)
    j = json.loads(run("campaign", small, "--json").stdout)
    check(c.returncode == 1, f"a violated keep exits 1 (got {c.returncode})")
    listed = re.findall(r"^  violation: ([0-9.]+) s to ([0-9.]+) s \(([0-9.]+) s outside\), ([0-9.]+) m beyond the "
                        r"(" + FACE + r") face at (-?[0-9.]+) m", c.stdout, re.M)
    verdict = re.search(r"HELD WITH (\d+) VIOLATIONS? totalling ([0-9.]+) s, worst ([0-9.]+) m beyond the (" + FACE
                        + r") face", c.stdout)
    check(verdict is not None and "NOT HELD" not in c.stdout, "the verdict reads 'held with N violations totalling X s, "
          "worst Y m beyond the ... face'")
    mine = violations_from(traj, box_of(json.load(open(small))))
    check(len(listed) == len(j["violations"]) == len(mine) > 0,
          f"the list, the JSON and the trajectory have the same violations ({len(listed)}, {len(j['violations'])}, "
          f"{len(mine)})")
    if verdict and listed and mine:
        n, total, worst, face = int(verdict[1]), float(verdict[2]), float(verdict[3]), verdict[4]
        check(n == len(listed), f"the verdict's count {n} is the list's {len(listed)}")
        check(abs(total - sum(float(v[2]) for v in listed)) <= 0.05 * len(listed) + 0.05,
              f"the verdict's total {total} s is the sum of the list's durations")
        w = max(mine, key=lambda v: v["worst"])
        check(abs(worst - w["worst"]) < 1e-3 and face == w["face"].replace("_", "-"),
              f"the worst, {worst} m beyond {face}, is the trajectory's ({w['worst']:.4f} m beyond {w['face']})")
        for v, m in zip(listed, mine):
            ok = (v[4] == m["face"].replace("_", "-") and abs(float(v[3]) - m["worst"]) < 1e-3
                  and float(v[0]) <= m["t_start"] + 1e-6 and float(v[1]) >= m["t_end"] - 1e-6)
            check(ok, f"violation from {v[0]} s: {v[3]} m beyond {v[4]}, the trajectory's {m['worst']:.4f} m beyond "
                      f"{m['face']} from {m['t_start']} s")
        for f in {v["face"] for v in mine}:
            lo, hi = box_of(json.load(open(small)))[f[1:]]
            deepest = max(v["worst"] for v in mine if v["face"] == f)
            at = (hi + deepest) if f[0] == "+" else (lo - deepest)
            check(re.search(rf"to change: campaign\.box\.{f[1:]}: .*beyond the \{f} face .*a face at {at:.3f} m",
                            c.stdout) is not None, f"what to change names campaign.box.{f[1:]} and the face at {at:.3f} m")
    check(j.get("verdict") == "violated" and j["met"] is False and all(
        v.get("face") in {s + a for s in "+-" for a in ("along_track", "cross_track", "radial")} for v in j["violations"]),
        "JSON: verdict violated, each violation with its face")

    # a keep whose flight window is too short: it stops, with no exchange after the stop, and says
    # to widen campaign.flight_time to a flight time it found outside the window
    s = json.loads(json.dumps(base))
    s["campaign"]["flight_time"] = [300, 600]
    s["campaign"]["duration"] = 5 * 86400
    short = os.path.join(d, "short.json")
    json.dump(s, open(short, "w"))
    c = run("campaign", short)
    j = json.loads(run("campaign", short, "--json").stdout)
    check(c.returncode == 1, f"a stopped keep exits 1 (got {c.returncode})")
    m = re.search(r"STOPPED at t = ([0-9.]+) s \(day [0-9.]+ of 5.00\)", c.stdout)
    check(m is not None and "NOT HELD" not in c.stdout, "the verdict reads 'stopped at t = ...'")
    check(j.get("verdict") == "stopped" and m is not None and abs(j.get("stopped_at", -1) - float(m[1])) < 0.05,
          "JSON: verdict stopped, stopped_at as the text says")
    check(all(x["t_e"] < j.get("stopped_at", -1) for x in j["sequence"]), "no exchange after the time the keep stopped at")
    adv = [a for a in j.get("what_to_change", []) if a["key"] == "campaign.flight_time"]
    fl = re.search(r"(?:below|above) it is ([0-9.]+) s", adv[0]["text"]) if adv else None
    check(fl is not None and not (300 <= float(fl[1]) <= 600),
          "what to change: campaign.flight_time, with a drift-stopping flight outside [300, 600] s")
    check("to change: campaign.flight_time:" in c.stdout, "the text says what to change")

    # the bundled keep: held, nothing to change, A and B over the keep, the drift's rate with drag
    c = run("campaign", keep_cfg)
    j = json.loads(run("campaign", keep_cfg, "--json").stdout)
    check(c.returncode == 0 and "HELD: no violation" in c.stdout and "to change" not in c.stdout,
          "the bundled keep is held with nothing to change")
    check(j.get("verdict") == "held" and j.get("what_to_change", []) == [] and j["violations"] == [], "JSON: held")
    # the config's ellipse: 50 m radial (A) and 50 m cross-track (B), its description
    check(abs(j.get("shape", {}).get("nominal", {}).get("A", 0) - 50) < 0.5 and abs(j.get("shape", {}).get("nominal", {}).get("B", 0) - 50) < 0.5,
          f"the nominal A, B are the config's 50 m, 50 m ({j.get('shape', {}).get('nominal')})")
    check(re.search(r"shape \(objective closest\): A [0-9.]+ to [0-9.]+ m, B [0-9.]+ to [0-9.]+ m", c.stdout) is not None,
          "the text gives A and B over the keep, closest by default")
    # the rate of change of the drift, against the drift measured at the end: the last catch's
    # drift plus its rate times the days since agrees with the final drift (two measurements)
    last = j["sequence"][-1]
    days = (j["final"]["t"] - last["t_m"]) / 86400
    predicted = last["after"]["drift_per_rev"] + last["after"].get("drift_rate_per_day", 0) * days
    check(abs(last["after"].get("drift_rate_per_day", 0)) > 1 and
          abs(predicted - j["final"]["drift_per_rev"]) < 0.2 * abs(j["final"]["drift_per_rev"]),
          f"with drag the drift changes by {last['after'].get('drift_rate_per_day', 0):.3f} m/rev per day: {predicted:.3f} "
          f"m/rev predicted at the end, {j['final']['drift_per_rev']:.3f} measured")
    check(re.search(r"after the keep .*drift .* m/rev, changing by [-+][0-9.e+-]+ m/rev per day", c.stdout) is not None,
          "the text gives the drift's rate of change")

    # bad input: the key and the value, exit 2
    s = json.loads(json.dumps(base))
    s["campaign"]["flight_time"] = [600, 300]
    bad = os.path.join(d, "bad.json")
    json.dump(s, open(bad, "w"))
    c = run("campaign", bad)
    check(c.returncode == 2 and "flight_time" in c.stderr, f"flight_time [600, 300] exits 2 naming the key: {c.stderr.strip()}")

finish()

#!/usr/bin/env python3
"""A no-answer names the bound that binds (issue 25 item 1), through the CLI.

Usage: cli_infeasible_test.py MASSX ROOT. The pair is the README quick start's (200 m apart,
drifting 3 m per orbit at 550 km), whose drift-stopping flights are all about 2700 s long.

What "binds" means is checked by its definition, not by reading the diagnosis back: relaxing
the bound named gives an answer, relaxing the others alone does not. The reachable values the
message gives are checked by using them: the speed it names is enough and 1e-4 less is not,
the separation it names is kept, a flight it names is a drift-stopping one by `exchange`'s own
drift (another path than the root finder's).
"""
import json
import os
import tempfile

from cli_util import MASSX, ROOT, check, failures, finish, run  # noqa: E402



PAIR = {
    "name": "my-pair",
    "frame": "rsw",
    "orbit": {"altitude": 550000, "inclination_deg": 97.6},
    "thrower": {"mass": 12, "relative_orbit": {"along_track_offset": -200, "drift_per_rev": 3}},
    "catcher": {"mass": 12},
    "payload": {"mass": 0.5},
}

with tempfile.TemporaryDirectory() as d:
    count = [0]

    def scenario(search, base=PAIR, **extra):
        s = json.loads(json.dumps(base))
        s["search"] = search
        s.update(extra)
        count[0] += 1
        path = os.path.join(d, f"s{count[0]}.json")
        json.dump(s, open(path, "w"))
        return path

    def optimize(search, objective="min-dv"):
        c = run("optimize", objective, scenario(search), "--json")
        return c.returncode, (json.loads(c.stdout) if c.stdout.strip() else {})

    def drift_after(t_e, t_m):
        """The relative drift after the exchange at (t_e, t_m), m/rev, as exchange reports it."""
        c = run("exchange", scenario({}), "--te", repr(t_e), "--tm", repr(t_m), "--json")
        j = json.loads(c.stdout)
        return j["after"]["relative"]["drift_per_rev"], j

    # 1. the case: the flight window binds, not the separation
    w = {"flight_time": [0, 1000], "min_separation": 50}
    rc, j = optimize(w)
    inf = j.get("infeasibility", {})
    check(rc == 1 and inf.get("binding") == ["flight_time"], "window case: binding is the flight window")
    check("the flight window binds, not the separation" in j.get("reason", "")
          and "widen search.flight_time" in j.get("reason", ""), "window case: the message blames the window")
    check(optimize({"flight_time": [0, 6000], "min_separation": 50})[0] == 0,
          "window case: widening search.flight_time alone gives an answer")
    check(optimize({"flight_time": [0, 1000]})[0] == 1, "window case: dropping the separation alone does not")
    above = inf.get("flight_above")
    if above is not None:
        rc2, j2 = optimize({"flight_time": [0, above * (1 + 1e-3)]}, "min-time")
        tau = j2["best"]["flight_time"] if rc2 == 0 else None
        check(tau is not None and 1000 < tau <= above * (1 + 1e-3),
              f"window case: the shortest flight above the window ({above} s) is reachable (min-time {tau})")
    else:
        check(False, "window case: flight_above is given")
    c = run("optimize", "min-dv", scenario({"flight_time": [0, 1000]}))
    check(c.returncode == 1 and "the flight window binds" in c.stdout + c.stderr
          and "not the" not in c.stdout + c.stderr, "window case without bounds: the window binds")

    # 2. a separation that really binds
    rc, j = optimize({"flight_time": [300, 6000], "min_separation": 500})
    inf = j.get("infeasibility", {})
    check(rc == 1 and inf.get("binding") == ["min_separation"], "500 m: binding is the separation")
    check("the separation binds" in j.get("reason", "") and "lower search.min_separation" in j.get("reason", ""),
          "500 m: the message names search.min_separation")
    widest = inf.get("widest_separation")
    if widest is not None:
        rc2, j2 = optimize({"flight_time": [300, 6000], "min_separation": widest})
        kept = j2["best"]["safety"]["min_distance"]["distance"] if rc2 == 0 else None
        check(rc2 == 0 and kept >= widest * (1 - 1e-9) and widest < 500,
              f"500 m: the widest separation named ({widest} m) is kept by an answer ({kept})")
    else:
        check(False, "500 m: widest_separation is given")
    check(optimize({"flight_time": [300, 6000]})[0] == 0, "500 m: dropping the separation gives an answer")

    # 3. a speed limit that really binds
    rc, j = optimize({"flight_time": [300, 6000], "max_throw_speed": 0.01})
    inf = j.get("infeasibility", {})
    check(rc == 1 and inf.get("binding") == ["max_throw_speed"], "0.01 m/s: binding is the speed limit")
    check("the speed limit binds" in j.get("reason", "") and "raise search.max_throw_speed" in j.get("reason", ""),
          "0.01 m/s: the message names search.max_throw_speed")
    v = inf.get("cheapest_speed")
    if v is not None:
        rc2, j2 = optimize({"flight_time": [300, 6000], "max_throw_speed": v * (1 + 1e-6)})
        rc3, _ = optimize({"flight_time": [300, 6000], "max_throw_speed": v * (1 - 1e-4)})
        check(rc2 == 0 and rc3 == 1, f"0.01 m/s: the speed named ({v} m/s) is enough and 1e-4 less is not")
    else:
        check(False, "0.01 m/s: cheapest_speed is given")

    # 4. the two together: each alone can be met, not both
    both = {"flight_time": [300, 6000], "max_throw_speed": 0.0598, "min_separation": 193}
    rc, j = optimize(both)
    inf = j.get("infeasibility", {})
    check(rc == 1 and inf.get("binding") == ["max_throw_speed", "min_separation"],
          "0.0598 m/s and 193 m: both bind")
    check("bind together" in j.get("reason", ""), "0.0598 m/s and 193 m: the message says together")
    check(optimize({**both, "max_throw_speed": 1})[0] == 0 and optimize({"flight_time": [300, 6000],
                                                                          "max_throw_speed": 0.0598})[0] == 0,
          "0.0598 m/s and 193 m: each alone gives an answer")

    # 5. a feasible arc between the samples is found (it was reported infeasible): its throw
    # keeps both bounds by exchange's own report
    rc, j = optimize({**both, "min_separation": 192})
    if rc == 0:
        o = j["best"]
        drift, e = drift_after(o["t_e"], o["t_m"])
        dv = sum(x * x for x in e["throw"]["dv"]) ** 0.5
        sep = e["safety"]["min_distance"]["distance"]
        check(abs(drift) < 1e-6 and dv <= 0.0598 and sep >= 192 * (1 - 1e-12),
              f"0.0598 m/s and 192 m: found, and exchange confirms it (drift {drift}, |dv| {dv}, {sep} m)")
    else:
        check(False, "0.0598 m/s and 192 m: a throw exists (the cheapest keeping 192 m needs 0.05979 m/s)")

    # 6. solve-drift-stop: the nearest flight outside its window, a drift stop by exchange
    c = run("solve-drift-stop", scenario({"flight_time": [0, 1000]}), "--te", "100", "--roots", "1", "--json")
    j = json.loads(c.stdout)
    above = j.get("flight_above")
    check(c.returncode == 1 and above is not None and "the shortest above it is" in j.get("reason", ""),
          "solve-drift-stop [0, 1000]: the shortest flight above is named")
    if above is not None:
        drift, _ = drift_after(100.0, 100.0 + above)
        check(abs(drift) < 1e-6, f"solve-drift-stop: the flight named ({above} s) stops the drift ({drift} m/rev)")
    c = run("solve-drift-stop", scenario({"flight_time": [300, 6000], "max_throw_speed": 0.01}), "--roots", "1", "--json")
    j = json.loads(c.stdout)
    v = j.get("slowest_dropped_speed")
    check(c.returncode == 1 and v is not None and "raise search.max_throw_speed" in j.get("reason", ""),
          "solve-drift-stop 0.01 m/s: the slowest dropped root's speed is named")
    if v is not None:
        c = run("solve-drift-stop", scenario({"flight_time": [300, 6000], "max_throw_speed": v * (1 + 1e-9)}),
                "--roots", "1", "--json")
        check(c.returncode == 0, f"solve-drift-stop: {v} m/s is enough")

    # 7. a keep whose flight window is too short: the campaign's key, not the speed limit
    keep = json.load(open(os.path.join(ROOT, "configs", "campaign-keep.json")))
    keep["campaign"]["flight_time"] = [0, 600]
    keep["campaign"]["max_exchanges"] = 1
    path = os.path.join(d, "keep.json")
    json.dump(keep, open(path, "w"))
    c = run("campaign", path)
    out = c.stdout + c.stderr
    check(c.returncode == 1 and "the flight window binds" in out and "widen campaign.flight_time" in out,
          "keep with a 600 s flight window: the window binds, campaign.flight_time named")

finish()

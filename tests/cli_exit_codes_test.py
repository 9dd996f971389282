#!/usr/bin/env python3
"""Issue 24: a value a user gives is answered (exit 0), found to have no answer (1) or refused as
bad input (2, a message starting "massx: error:"); never an internal error (3) or a signal.

Usage: cli_exit_codes_test.py MASSX ROOT [--jobs N] [--max-scenario-runs N] [--seed S]
                              [--timeout SECONDS] [--list]

The inputs (ROOT is the source tree):
  - every scenario of the fuzz corpus (tests/fuzz/corpus/scenario/) and every bad-input file
    (tests/data/bad/*.json), through each subcommand that reads a scenario: propagate, exchange,
    solve-drift-stop, optimize closest, error-budget --samples 200 --threads 1, truth, campaign;
    and the bad-input files once more with the options tests/data/bad/manifest.txt gives them;
  - the numeric corpus (tests/fuzz/corpus/numeric/: raw doubles for fuzz_numeric.cpp, read the
    same way: a selector byte, then ω, epoch, the three masses, both states, t_e, t_m and the
    search window's extra numbers) turned into scenario files, the times both in the file and as
    --te/--tm (non-finite doubles, which JSON cannot hold, are written 1e400 in the file and as
    nan/inf on the command line);
  - every option of every subcommand (lib/src/commands/*.cpp, app/main.cpp's sweep) given values
    out of its range: non-finite, negative, zero, huge, not a number, empty.
The scenario runs (files x subcommands) are many and some are slow in a sanitizer build: with
--max-scenario-runs N a seeded sample of N of them is run (the same N every time for a seed),
together with every option case and every known exception below. Runs go --jobs at a time
(default 2), each in a scratch directory (the files an option names are written there).

EXPECTED_EXIT_3 lists the runs that exit 3 today (issue 24 is to make them exit 2): each must
still exit 3 (so that this list is emptied as they are fixed), any other exit 3 fails the test.
"""

import argparse
import concurrent.futures
import copy
import json
import math
import os
import random
import struct
import subprocess
import sys
import tempfile
import time

# Runs that exit 3 at 5141343 (label: the internal error's message). Issue 24 ("validate once")
# makes them exit 2; remove each from here when it does (the test fails while one listed here
# exits anything but 3, so that the list stays true).
EXPECTED_EXIT_3 = {
    # empty: a campaign flight window ending before the shortest flight the reshape searches
    # (1e-16 s, 5e-324 s) exited 3 until issue 24; reshape now notes it and finds nothing (exit 1)
}

# (words before the scenario file, words after it)
SUBCOMMANDS = [
    (["propagate"], []),
    (["exchange"], []),
    (["solve-drift-stop"], []),
    (["optimize", "closest"], []),
    (["error-budget"], ["--samples", "200", "--threads", "1"]),
    (["truth"], []),
    (["campaign"], []),
]

# values out of range for any number: non-finite, negative, zero, huge, tiny, not numbers
BAD_NUMBERS = ["nan", "-nan", "inf", "-inf", "-1", "0", "-0", "1e308", "-1e308", "1e400",
               "4.9e-324", "99999999999999999999", "abc", "", "1e3x"]
BAD_COUNTS = ["0", "-1", "1.5", "nan", "inf", "1e30", "99999999999999999999", "-99999999999999999999",
              "18446744073709551616", "abc", ""]


def numeric_scenarios(root):
    """(name, scenario dict, t_e, t_m) for each numeric corpus input, read as fuzz_numeric.cpp does."""
    d = os.path.join(root, "tests/fuzz/corpus/numeric")
    out = []
    for name in sorted(os.listdir(d)):
        with open(os.path.join(d, name), "rb") as f:
            data = f.read()
        if not data:
            continue
        which, rest = data[0], data[1:]
        vals = []
        while len(rest) >= 8:
            vals.append(struct.unpack("<d", rest[:8])[0])
            rest = rest[8:]
        vals += [0.0] * (25 - len(vals))
        it = iter(vals)
        nxt = lambda: next(it)
        omega, epoch = nxt(), nxt()
        m_t, m_c, m_p = nxt(), nxt(), nxt()
        s_t = [nxt() for _ in range(6)]
        s_c = [nxt() for _ in range(6)]
        t_e, t_m = nxt(), nxt()
        extra = [nxt() for _ in range(4)]
        sc = {
            "name": "numeric-" + name, "frame": "paper",
            "orbit": {"mean_motion": omega, "inclination_deg": 51.6},
            "epoch": epoch,
            "thrower": {"mass": m_t, "position": s_t[:3], "velocity": s_t[3:]},
            "catcher": {"mass": m_c, "position": s_c[:3], "velocity": s_c[3:]},
            "payload": {"mass": m_p},
            "throw": {"t_e": t_e, "t_m": t_m},
        }
        kind = which % 5
        if kind == 2:
            sc["search"] = {"flight_time": [0, abs(t_m - t_e)]}
        elif kind == 3:
            lo = abs(extra[0])
            sc["search"] = {"t_e": [t_e, t_m], "flight_time": [lo, lo + abs(extra[1])]}
            if which // 15 % 2 == 1:
                sc["search"]["min_separation"] = extra[2]
        elif kind == 4:
            sc["errors"] = {"capture_radius": abs(extra[0])}
        out.append((name, sc, t_e, t_m))
    return out


def finite_json(x):
    """A JSON text for any Python value; a non-finite double becomes 1e400 (the parser's overflow)."""
    if isinstance(x, float) and not math.isfinite(x):
        return "1e400" if (x > 0 or math.isnan(x)) else "-1e400"
    if isinstance(x, dict):
        return "{" + ", ".join(json.dumps(k) + ": " + finite_json(v) for k, v in x.items()) + "}"
    if isinstance(x, list):
        return "[" + ", ".join(finite_json(v) for v in x) + "]"
    return json.dumps(x)


def cli_number(x):
    return repr(x) if math.isfinite(x) else ("nan" if math.isnan(x) else ("inf" if x > 0 else "-inf"))


def scenario_runs(root, tmp):
    """(label, argv) for every scenario file through every subcommand, and the manifest's options."""
    files = []
    fz = os.path.join(root, "tests/fuzz/corpus/scenario")
    files += [("fuzz/" + n, os.path.join(fz, n)) for n in sorted(os.listdir(fz))]
    bad = os.path.join(root, "tests/data/bad")
    files += [("bad/" + n, os.path.join(bad, n)) for n in sorted(os.listdir(bad)) if n.endswith(".json")]
    extra = []
    for name, sc, t_e, t_m in numeric_scenarios(root):
        path = os.path.join(tmp, "numeric-" + name + ".json")
        with open(path, "w") as f:
            f.write(finite_json(sc))
        files.append(("numeric/" + name, path))
        te, tm = cli_number(t_e), cli_number(t_m)
        window = cli_number(abs(t_m - t_e)) if math.isfinite(t_m - t_e) else cli_number(t_m - t_e)
        extra += [
            (f"numeric/{name}: exchange --te {te} --tm {tm}", ["exchange", path, "--te", te, "--tm", tm]),
            (f"numeric/{name}: solve-drift-stop --te {te} --window {window}",
             ["solve-drift-stop", path, "--te", te, "--window", window]),
            (f"numeric/{name}: error-budget --te {te} --tm {tm}",
             ["error-budget", path, "--te", te, "--tm", tm, "--samples", "200", "--threads", "1"]),
            (f"numeric/{name}: truth --te {te} --tm {tm}", ["truth", path, "--te", te, "--tm", tm]),
        ]
    runs = []
    for label, path in files:
        for head, tail in SUBCOMMANDS:
            runs.append((f"{label}: {' '.join(head + tail)}", head + [path] + tail))
    runs += extra
    with open(os.path.join(bad, "manifest.txt")) as f:
        for line in f:
            if not line.strip() or line.startswith("#"):
                continue
            parts = [p.strip() for p in line.split("|")]
            words = parts[1].split()
            runs.append((f"bad/{parts[0]}: manifest {parts[1]}",
                         [words[0], os.path.join(bad, parts[0])] + words[1:]))
    return runs


# JSON-representable values out of range for a number in a scenario file
MUTANT_NUMBERS = [-1, 0, -0.0, 1e308, -1e308, 5e-324, 1e16, -1e16, 1e-16]
MUTANT_OTHER = ["", "x", None, True, [], {}]


def leaves(x, pointer=""):
    """(JSON pointer, value) of every number and string in x, depth first."""
    if isinstance(x, dict):
        for k, v in x.items():
            yield from leaves(v, pointer + "/" + k)
    elif isinstance(x, list):
        for i, v in enumerate(x):
            yield from leaves(v, f"{pointer}/{i}")
    elif isinstance(x, (int, float, str)) and not isinstance(x, bool):
        yield pointer, x


def replaced(x, pointer, value):
    y = copy.deepcopy(x)
    keys = pointer.split("/")[1:]
    node = y
    for k in keys[:-1]:
        node = node[int(k)] if isinstance(node, list) else node[k]
    last = keys[-1]
    if isinstance(node, list):
        node[int(last)] = value
    else:
        node[last] = value
    return y


# a keep's duration in the mutants, s: the bundled 30 days take a second in a release build and
# some mutants (a satellite's velocity -1 m/s) a hundred; 2 days ask the same questions
KEEP_DURATION = 2 * 86400


def mutation_runs(root, tmp):
    """(label, argv, (path, document)): every number and string of every bundled scenario
    (configs/, not the sweep grids; a keep shortened to KEEP_DURATION) replaced by each value out
    of range, through every subcommand. The file is written only if the run is chosen."""
    cfg = os.path.join(root, "configs")
    runs = []
    for name in sorted(os.listdir(cfg)):
        if not name.endswith(".json") or name.startswith("sweep-"):
            continue
        with open(os.path.join(cfg, name)) as f:
            base = json.load(f)
        if base.get("campaign", {}).get("goal") == "keep":
            base["campaign"]["duration"] = KEEP_DURATION
        for pointer, old in leaves(base):
            if pointer in ("/name", "/description"):
                continue
            values = MUTANT_NUMBERS if isinstance(old, (int, float)) else MUTANT_OTHER
            for v in values:
                stem = f"{name[:-5]}{pointer}={json.dumps(v)}"
                path = os.path.join(tmp, "mutant-" + stem.replace("/", "~") + ".json")
                doc = replaced(base, pointer, v)
                for head, tail in SUBCOMMANDS:
                    runs.append((f"mutant {stem}: {' '.join(head + tail)}", head + [path] + tail,
                                 (path, doc)))
    return runs


def option_runs(root, tmp):
    """(label, argv): each option of each subcommand given values out of its range."""
    cfg = lambda n: os.path.join(root, "configs", n)
    p21, p3, iss, reshape = cfg("paper-2.1.json"), cfg("paper-3.json"), cfg("paper-2.1-iss.json"), \
        cfg("campaign-reshape.json")
    runs = []

    def each(label, argv_of, values):
        for v in values:
            runs.append((f"option {label} {v!r}", argv_of(v)))

    # times: finite_number() (absolute times, any finite value is in range, so huge ones too)
    times = BAD_NUMBERS + ["1e15", "-1e15", "1e300"]
    each("propagate --to", lambda v: ["propagate", p21, "--to", v], times)
    each("propagate --step", lambda v: ["propagate", p21, "--step", v], BAD_NUMBERS + ["1e-300"])
    each("propagate --body", lambda v: ["propagate", p21, "--body", v], ["payload", "", "THROWER"])
    for sub, f in (("exchange", p3), ("truth", iss)):
        each(f"{sub} --te", lambda v, s=sub, f=f: [s, f, "--te", v], times)
        each(f"{sub} --tm", lambda v, s=sub, f=f: [s, f, "--tm", v], times)
        each(f"{sub} --te/--tm", lambda v, s=sub, f=f: [s, f, "--te", v, "--tm", v], ["1e15", "1e300", "-1e300"])
        each(f"{sub} --tm after --te 0", lambda v, s=sub, f=f: [s, f, "--te", "0", "--tm", v],
             ["1e15", "1e300", "4.9e-324", "1e-300"])
        each(f"{sub} --dv", lambda v, s=sub, f=f: [s, f, "--dv", v, v, v],
             BAD_NUMBERS + ["1e6", "-3e8"])
        each(f"{sub} --dv 2 components", lambda v, s=sub, f=f: [s, f, "--dv", v, v], ["0"])
    for sub, f in (("exchange", p3), ("solve-drift-stop", p21), ("optimize", p3), ("truth", iss)):
        pre = [sub, "closest", f] if sub == "optimize" else [sub, f]
        each(f"{sub} --safety-revs", lambda v, pre=pre: pre + ["--safety-revs", v],
             BAD_NUMBERS + ["1e4", "10001", "1e-300"])
    each("solve-drift-stop --roots", lambda v: ["solve-drift-stop", p21, "--roots", v], BAD_COUNTS + ["1001"])
    each("solve-drift-stop --window", lambda v: ["solve-drift-stop", p21, "--window", v],
         BAD_NUMBERS + ["1e-300", "1e12"])
    each("solve-drift-stop --te", lambda v: ["solve-drift-stop", p21, "--te", v], times)
    each("solve-drift-stop --te/--window", lambda v: ["solve-drift-stop", p21, "--te", v, "--window", "100"],
         ["1e15", "1e300", "-1e300"])
    each("optimize objective", lambda v: ["optimize", v, p3], ["", "fastest", "CLOSEST", "nan"])
    eb = lambda *a: ["error-budget", p3] + list(a) + ["--samples", "200", "--threads", "1"]
    each("error-budget --te", lambda v: eb("--te", v), times)
    each("error-budget --tm", lambda v: eb("--tm", v), times)
    each("error-budget --te/--tm", lambda v: eb("--te", v, "--tm", v), ["1e15", "1e300"])
    each("error-budget --tm after --te 0", lambda v: eb("--te", "0", "--tm", v), ["1e15", "1e300", "1e-300"])
    each("error-budget --plan", lambda v: eb("--plan", v), ["", "fastest", "min-time --te 5"])
    each("error-budget --plan drift-stop --te", lambda v: eb("--plan", "drift-stop", "--te", v),
         ["1e15", "-1e15", "1e300", "nan"])
    each("error-budget --samples", lambda v: ["error-budget", p3, "--samples", v, "--threads", "1"],
         BAD_COUNTS + ["20000001"])
    each("error-budget --seed", lambda v: ["error-budget", p3, "--samples", "200", "--threads", "1", "--seed", v],
         BAD_COUNTS + ["18446744073709551615"])
    each("error-budget --threads", lambda v: ["error-budget", p3, "--samples", "200", "--threads", v],
         BAD_COUNTS + ["65"])
    each("truth --revs", lambda v: ["truth", iss, "--revs", v], BAD_COUNTS + ["1001"])
    each("truth --gravity", lambda v: ["truth", iss, "--gravity", v], ["", "moon", "J2"])
    each("truth --plan", lambda v: ["truth", iss, "--plan", v], ["", "fastest"])
    each("truth --plan drift-stop --te", lambda v: ["truth", iss, "--plan", "drift-stop", "--te", v],
         ["1e15", "1e300", "-1e300", "nan"])
    nowhere = "/nonexistent-massx-dir/x"
    for sub, f in (("exchange", p3), ("optimize", p3), ("truth", iss), ("campaign", reshape)):
        pre = [sub, "closest", f] if sub == "optimize" else [sub, f]
        each(f"{sub} --trajectory", lambda v, pre=pre: pre + ["--trajectory", v], ["", nowhere, tmp])
    for sub, f in (("truth", iss), ("campaign", cfg("campaign-reshape-iss.json"))):
        each(f"{sub} --oem", lambda v, s=sub, f=f: [s, f, "--oem", v], ["", nowhere, tmp])
    # the scenario argument itself
    for head, tail in SUBCOMMANDS:
        each(f"{head[0]} scenario", lambda v, head=head, tail=tail: head + [v] + tail,
             ["", "/nonexistent-massx-file.json", tmp, "/dev/null"])
    # the sweep: its options and grids (a grid over paper-3's payload mass)
    grid = os.path.join(tmp, "grid.json")
    with open(grid, "w") as f:
        json.dump({"base": p3, "command": ["exchange"],
                   "axes": [{"pointer": "/payload/mass", "values": [1, 2]}]}, f)
    each("sweep --jobs", lambda v: ["sweep", grid, "--jobs", v], BAD_COUNTS + ["257"])
    each("sweep --shard", lambda v: ["sweep", grid, "--shard", v],
         ["", "1", "0/0", "2/2", "3/2", "-1/2", "1/-2", "a/b", "0/99999999999999999999999", "1/2/3"])
    for name, g in (("bad command", {"base": p3, "command": ["bogus"], "axes": []}),
                    ("bad pointer", {"base": p3, "command": ["exchange"],
                                     "axes": [{"pointer": "/nowhere/x", "values": [1]}]}),
                    ("bad values", {"base": p3, "command": ["exchange"],
                                    "axes": [{"pointer": "/payload/mass", "values": [-1, 0, 1e308]}]}),
                    ("option value", {"base": p3, "command": ["exchange", "--tm", "nan"], "axes": []})):
        path = os.path.join(tmp, "grid-" + name.replace(" ", "_") + ".json")
        with open(path, "w") as f:
            json.dump(g, f)
        runs.append((f"sweep grid {name}", ["sweep", path]))
    return runs


def run_one(massx, tmp, argv, timeout):
    t0 = time.monotonic()
    try:
        p = subprocess.run([massx, *argv], capture_output=True, text=True, errors="replace",
                           timeout=timeout, cwd=tmp, stdin=subprocess.DEVNULL)
        return p.returncode, p.stderr, time.monotonic() - t0
    except subprocess.TimeoutExpired:
        return None, "", time.monotonic() - t0


def sample(runs, n, rng):
    """n of runs chosen by rng (all when n is 0 or not smaller), with every EXPECTED_EXIT_3 run."""
    if not n or n >= len(runs):
        return list(runs)
    chosen = rng.sample(runs, n)
    have = {r[0] for r in chosen}
    return chosen + [r for r in runs if r[0] in EXPECTED_EXIT_3 and r[0] not in have]


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("massx")
    ap.add_argument("root")
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--max-scenario-runs", type=int, default=0,
                    help="a seeded sample of the corpus runs (0: all)")
    ap.add_argument("--mutant-runs", type=int, default=3000,
                    help="a seeded sample of the mutated bundled scenarios (0: all)")
    ap.add_argument("--seed", type=int, default=24)
    ap.add_argument("--timeout", type=float, default=300)
    ap.add_argument("--list", action="store_true", help="print the runs, do not run them")
    ap.add_argument("--verbose", action="store_true", help="print each run's exit code")
    a = ap.parse_args()
    a.root = os.path.abspath(a.root)
    tmp = tempfile.mkdtemp(prefix="massx-exit-codes-")
    scen = scenario_runs(a.root, tmp)
    opts = option_runs(a.root, tmp)
    mutants = mutation_runs(a.root, tmp)
    everything = scen + opts + [(l, argv) for l, argv, _ in mutants]
    labels = [r[0] for r in everything]
    order = {l: i for i, l in enumerate(labels)}
    if len(order) != len(labels):
        dup = sorted({l for l in labels if labels.count(l) > 1})
        sys.exit(f"duplicate labels: {dup}")
    unknown = set(EXPECTED_EXIT_3) - set(order)
    if unknown:
        sys.exit(f"EXPECTED_EXIT_3 names runs that do not exist: {sorted(unknown)}")
    rng = random.Random(a.seed)
    chosen_scen = sample(scen, a.max_scenario_runs, rng)
    chosen_mut = sample(mutants, a.mutant_runs, rng)
    for _, _, (path, doc) in chosen_mut:
        with open(path, "w") as f:
            json.dump(doc, f)
    runs = sorted(chosen_scen + opts + [(l, argv) for l, argv, _ in chosen_mut], key=lambda r: order[r[0]])
    if a.list:
        for l, argv in runs:
            print(l, "::", " ".join(argv))
        return 0
    print(f"{len(runs)} runs: {len(chosen_scen)} of {len(scen)} corpus runs, {len(opts)} option runs, "
          f"{len(chosen_mut)} of {len(mutants)} mutant runs (seed {a.seed}); {a.jobs} at a time")
    t0 = time.monotonic()
    failures, codes, slow = [], {}, []
    with concurrent.futures.ThreadPoolExecutor(a.jobs) as ex:
        futs = {ex.submit(run_one, a.massx, tmp, argv, a.timeout): (label, argv) for label, argv in runs}
        for fut in concurrent.futures.as_completed(futs):
            label, argv = futs[fut]
            rc, err, secs = fut.result()
            slow.append((secs, label))
            if a.verbose:
                print(f"{rc} {secs:.2f}s {label} :: {err.strip().splitlines()[0] if err.strip() else ''}")
            codes[rc] = codes.get(rc, 0) + 1
            cmd = "massx " + " ".join(argv)
            first = err.strip().splitlines()[0] if err.strip() else ""
            if rc is None:
                failures.append(f"{label}: did not finish in {a.timeout} s\n    {cmd}")
            elif rc < 0:
                failures.append(f"{label}: killed by signal {-rc}\n    {cmd}\n    {err.strip()[-400:]}")
            elif rc == 3 and label in EXPECTED_EXIT_3:
                pass
            elif label in EXPECTED_EXIT_3:
                failures.append(f"{label}: exits {rc} now, not 3: remove it from EXPECTED_EXIT_3\n    {cmd}")
            elif rc not in (0, 1, 2):
                failures.append(f"{label}: exit {rc}\n    {cmd}\n    {first}")
            elif rc == 2 and not err.startswith("massx: error:"):
                failures.append(f"{label}: exit 2 without a message starting \"massx: error:\"\n"
                                f"    {cmd}\n    stderr: {err.strip()[:300]!r}")
    print("exit codes:", ", ".join(f"{k}: {v}" for k, v in sorted(codes.items(), key=lambda kv: str(kv[0]))),
          f"in {time.monotonic() - t0:.1f} s")
    print("slowest:", "; ".join(f"{l} {s:.1f} s" for s, l in sorted(slow, reverse=True)[:5]))
    print(f"known exit 3 (EXPECTED_EXIT_3): {len(EXPECTED_EXIT_3)}")
    for f in sorted(failures):
        print("FAIL:", f)
    print("cli.exit_codes:", "FAILED" if failures else "ok", f"({len(failures)} failures)")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())

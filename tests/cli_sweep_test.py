#!/usr/bin/env python3
"""One code path for the command line and the sweep (issue 11).

Usage: cli_sweep_test.py MASSX CONFIGS_DIR
1. Every subcommand on every scenario in configs/: `massx SUB ... --json` and a one-point sweep
   of the same command with "rows": "full" give the same JSON report, and the exit code matches
   the row's status (0 ok, 1 no_solution, 2 error).
2. The defects seen: a sweep over /throw/t_e through solve-drift-stop is not refused for
   throw.t_m; a misspelled or missing pointer is refused up front (exit 2, nearest path); a
   sweep whose points all fail exits 1; --resume refuses a file that is not this grid's output.
"""

import glob
import json
import os
import subprocess
import sys
import tempfile

MASSX, CONFIGS = sys.argv[1], os.path.abspath(sys.argv[2])
TMP = tempfile.mkdtemp(prefix="massx-sweep-")
failures = []


def check(cond, what):
    if not cond:
        failures.append(what)
        print("FAIL:", what)


def run(*args):
    return subprocess.run([MASSX, *map(str, args)], capture_output=True, text=True, timeout=600)


def sweep(grid, *extra, name="g"):
    path = os.path.join(TMP, name + ".json")
    with open(path, "w") as f:
        json.dump(grid, f)
    out = os.path.join(TMP, name + ".jsonl")
    if os.path.exists(out) and "--resume" not in extra:
        os.remove(out)
    p = run("sweep", path, "--out", out, *extra)
    rows = []
    if os.path.exists(out):
        with open(out) as f:
            rows = [json.loads(l) for l in f if l.strip()]
    return p, rows, out


COMMANDS = [["propagate"], ["exchange"], ["solve-drift-stop"], ["solve-drift-stop", "--roots", "5"],
            ["optimize", "closest"], ["optimize", "min-dv"], ["optimize", "min-time"],
            ["error-budget", "--samples", "2000"], ["error-budget", "--plan", "drift-stop", "--samples", "2000"],
            ["error-budget", "--plan", "min-dv", "--samples", "2000"],
            ["truth", "--plan", "drift-stop", "--retarget"], ["truth", "--gravity", "two-body"],
            ["campaign"]]
STATUS = {0: "ok", 1: "no_solution", 2: "error"}

configs = [c for c in sorted(glob.glob(os.path.join(CONFIGS, "*.json")))
           if not os.path.basename(c).startswith("sweep-")]
compared = 0
for cfg in configs:
    for cmd in COMMANDS:
        # the scenario goes after the subcommand's positionals (optimize's objective)
        argv = cmd[:2] + [cfg] + cmd[2:] if cmd[0] == "optimize" else cmd[:1] + [cfg] + cmd[1:]
        cli = run(*argv, "--json")
        what = f"{os.path.basename(cfg)}: {' '.join(cmd)}"
        p, rows, _ = sweep({"base": cfg, "command": cmd, "rows": "full"})
        check(p.returncode in (0, 1) and len(rows) == 1, f"{what}: sweep exit {p.returncode}, {len(rows)} rows; {p.stderr.strip()}")
        if len(rows) != 1:
            continue
        row = rows[0]
        check(row["status"] == STATUS.get(cli.returncode), f"{what}: CLI exit {cli.returncode}, row status {row['status']}")
        if cli.returncode in (0, 1) and cli.stdout.strip():
            check(row.get("output") == json.loads(cli.stdout), f"{what}: the row's report differs from the CLI's")
            compared += 1
        if cli.returncode == 1:
            check(row.get("reason", "") in cli.stderr, f"{what}: reason {row.get('reason')} not in {cli.stderr!r}")
check(compared >= 35, f"only {compared} reports compared")
print(f"{compared} CLI reports equal to their one-point sweeps")

# search.min_separation over a grid, with --safety-revs: each row is the CLI's report for the
# point's scenario (the bound inactive, active, unreachable)
P3 = os.path.join(CONFIGS, "paper-3.json")
with open(P3) as f:
    base3 = json.load(f)
seps = [50.0, 150.0, 1e6]
cmd = ["optimize", "min-dv", "--safety-revs", "2"]
p, rows, _ = sweep({"base": base3, "command": cmd, "rows": "full",
                    "axes": [{"pointer": "/search/min_separation", "values": seps}]}, name="sep")
check(p.returncode == 0 and [r["status"] for r in rows] == ["ok", "ok", "no_solution"],
      f"min_separation sweep: exit {p.returncode}, {[r['status'] for r in rows]}")
for sep, row in zip(seps, rows):
    point = json.loads(json.dumps(base3))
    point["search"]["min_separation"] = sep
    path = os.path.join(TMP, f"sep-{sep:g}.json")
    with open(path, "w") as f:
        json.dump(point, f)
    cli = run(*cmd[:2], path, *cmd[2:], "--json")
    check(STATUS.get(cli.returncode) == row["status"] and row.get("output") == json.loads(cli.stdout),
          f"min_separation {sep:g} with --safety-revs 2: the sweep row is the CLI's report")
check(rows[1]["output"]["best"]["active_bounds"] == ["min_separation"] and
      abs(rows[1]["output"]["best"]["safety"]["min_distance"]["distance"] - 150.0) < 1e-6,
      "min_separation 150 m in the sweep: active, kept to 1e-6 m")

P21 = os.path.join(CONFIGS, "paper-2.1.json")
# a sweep over the throw time through solve-drift-stop, with throw.t_m = 1500 in the base
with open(P21) as f:
    base = json.load(f)
base["throw"] = {"t_e": 0, "t_m": 1500}
base.pop("search")
p, rows, _ = sweep({"base": base, "command": ["solve-drift-stop", "--roots", "1"],
                    "axes": [{"pointer": "/throw/t_e", "linspace": [0, 5700, 20]}]}, name="te")
check(p.returncode == 0 and len(rows) == 20 and all(r["status"] == "ok" for r in rows),
      f"t_e sweep through solve-drift-stop: {[r.get('reason') for r in rows if r['status'] != 'ok'][:2]}")
cli = run("solve-drift-stop", P21, "--te", 2000, "--roots", 1, "--json")
# a pointer with a typo, and one whose object the base lacks
p, rows, _ = sweep({"base": P21, "command": ["exchange"], "axes": [{"pointer": "/payload/mas", "values": [1, 2]}]}, name="typo")
check(p.returncode == 2 and "/payload/mas" in p.stderr and 'did you mean "mass"' in p.stderr and not rows,
      f"typo pointer: exit {p.returncode}: {p.stderr.strip()}")
nobase = dict(base)
nobase.pop("errors")
p, rows, _ = sweep({"base": nobase, "command": ["error-budget"],
                    "axes": [{"pointer": "/errors/capture_radius", "values": [1, 2]}]}, name="missing")
check(p.returncode == 2 and "no such field in the base scenario" in p.stderr and not rows,
      f"missing pointer: exit {p.returncode}: {p.stderr.strip()}")
# all points fail: exit 1
p, rows, _ = sweep({"base": P21, "command": ["exchange", "--tm", "1e13"],
                    "axes": [{"pointer": "/payload/mass", "values": [1, 2]}]}, name="allfail")
check(p.returncode == 1 and [r["status"] for r in rows] == ["error", "error"] and "--tm" in rows[0]["reason"],
      f"every point an error row: exit {p.returncode} {p.stderr.strip()}")
p, rows, _ = sweep({"base": P21, "command": ["optimize", "min-time"],
                    "axes": [{"pointer": "/payload/mass", "values": [1, 2]}]}, name="allfail2")
check(p.returncode == 1 and len(rows) == 2 and all(r["status"] != "ok" for r in rows)
      and "0 ok" in p.stderr, f"all points without an answer: exit {p.returncode}, {p.stderr.strip()}")
# --resume trusts no junk and no other grid
grid = {"base": P21, "command": ["exchange"], "axes": [{"pointer": "/payload/mass", "values": [1, 2, 3]}]}
junk = os.path.join(TMP, "junk.jsonl")
with open(junk, "w") as f:
    f.write('{"index":0}\n')
gpath = os.path.join(TMP, "resume.json")
with open(gpath, "w") as f:
    json.dump(grid, f)
p = run("sweep", gpath, "--out", junk, "--resume")
check(p.returncode == 2 and "line 1" in p.stderr and "not resuming" in p.stderr, f"junk resume: {p.returncode} {p.stderr.strip()}")
other = dict(grid, axes=[{"pointer": "/payload/mass", "values": [1, 5, 6]}])
p, rows, out = sweep(other, name="other")
with open(out) as f:
    first = f.readline()
part = os.path.join(TMP, "part.jsonl")
with open(part, "w") as f:
    f.write(first)  # index 0, values {1}: same values, another grid
p = run("sweep", gpath, "--out", part, "--resume")
check(p.returncode == 2 and "another grid" in p.stderr, f"another grid's rows: {p.returncode} {p.stderr.strip()}")
p, rows, out = sweep(grid, name="resume-ok")
with open(out) as f:
    lines = f.readlines()
with open(part, "w") as f:
    f.write(lines[0])
p = run("sweep", gpath, "--out", part, "--resume")
with open(part) as f:
    check(p.returncode == 0 and f.readlines() == lines, f"a genuine resume completes the file: {p.stderr.strip()}")

print(f"{len(failures)} failed" if failures else "all checks passed")
sys.exit(1 if failures else 0)

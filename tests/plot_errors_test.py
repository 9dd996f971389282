#!/usr/bin/env python3
"""Every error path of scripts/plot.py: exit 2, one line "plot.py: error: ..." on stderr naming the
file or option, no traceback, and no output file (nor a temporary one) written. Then what the
figures promise: a keep's y-limits hold all of the data with the samples outside the box in red
and the legend outside the panels, sweep axes named by direction in the scenario's frame, log
axes for logspace grids. Inputs are written here; massx is not needed.

  plot_errors_test.py ROOT
"""
import importlib.util
import json
import os
import subprocess
import sys
import tempfile

root = sys.argv[1]
plot = os.path.join(root, "scripts", "plot.py")
py = "/usr/bin/python3" if os.path.exists("/usr/bin/python3") else sys.executable
failures, passed = [], 0


def check(name, cond, detail=""):
    global passed
    if cond:
        passed += 1
    else:
        failures.append(f"{name}: {detail}")
        print(f"FAIL {name}: {detail}")


d = tempfile.mkdtemp(prefix="plot-errors-")


def write(name, text, mode="w"):
    p = os.path.join(d, name)
    with open(p, mode) as f:
        f.write(text)
    return p


TRAJ_HEAD = ("# massx trajectory of scenario s; frame paper; m, m/s\n"
             "# throw t_e = 1 s, catch t_m = 2 s\n")
traj = write("traj.csv", TRAJ_HEAD + "t,body,x,y,z,vx,vy,vz\n" + "".join(
    f"{t},{b},{t},1,2,0,0,0\n" for t in (0, 1, 2, 3) for b in ("thrower", "payload", "catcher", "relative")))
bad_row = write("badrow.csv", TRAJ_HEAD + "t,body,x,y,z,vx,vy,vz\n0,thrower,1,two,3,0,0,0\n")
bad_frame = write("badframe.csv", TRAJ_HEAD.replace("frame paper", "frame eci") +
                  "t,body,x,y,z,vx,vy,vz\n0,thrower,1,2,3,0,0,0\n")
garbage = write("garbage.csv", "hello\nworld\n")
binary = write("binary.csv", b"\x89PNG\r\n\x1a\n\xff\xfe\x00\x01", "wb")
missing = os.path.join(d, "missing.csv")
KEEP_HEAD = ("# massx campaign keep trajectory of scenario k: the thrower about the catcher; m; box along_track "
             "[-100, 100], cross_track [-50, 50], radial [-40, 40]\n"
             "# events: thrower throws at 86400 s, catcher catches at 88000 s\n")
keep_rows = [(t * 3600.0, 30 + 2.0 * t, 10.0, -5.0) for t in range(0, 72)]  # along-track up to 172 m: outside
keep = write("keep.csv", KEEP_HEAD + "t,along_track,cross_track,radial\n" +
             "".join(f"{t},{a},{c},{r}\n" for t, a, c, r in keep_rows))
keep_nobox = write("keep-nobox.csv", "# massx campaign keep trajectory of scenario k\n"
                   "t,along_track,cross_track,radial\n0,1,2,3\n")
keep_badrow = write("keep-badrow.csv", KEEP_HEAD + "t,along_track,cross_track,radial\n0,1,x,3\n")
keep_norows = write("keep-norows.csv", KEEP_HEAD + "t,along_track,cross_track,radial\n")
rows = write("rows.jsonl", "".join(json.dumps(
    {"index": i, "values": {"/payload/mass": m, "/thrower/velocity/0": v}, "status": "ok",
     "results": {"dv_norm": m - v, "dv": [1, 2, 3]}}) + "\n"
    for i, (m, v) in enumerate((m, v) for m in (0.2, 1.0, 5.0) for v in (-0.3, -0.2))))
rows_notjson = write("rows-bad.jsonl", '{"index": 0, "values": {"/payload/mass": 1}}\nnot json\n')
rows_novalues = write("rows-novalues.jsonl", '{"index": 0}\n')
rows_empty = write("rows-empty.jsonl", "\n")
grid_notjson = write("grid-bad.json", "{\"base\": ")
grid_noaxes = write("grid-noaxes.json", '{"base": {}}')
grid_nobase = write("grid-nobase.json", '{"base": "nowhere.json", "axes": []}')
grid_frame = write("grid-frame.json", '{"base": {"frame": "eci"}, "axes": []}')
outdir = os.path.join(d, "out")
os.mkdir(outdir)
out = os.path.join(outdir, "fig.png")
SWEEP = ["sweep", rows, out, "--x", "/payload/mass", "--y", "/thrower/velocity/0", "--z", "dv_norm"]

# (name, arguments, words the message must contain)
cases = []
for kind in ("exchange", "relative", "campaign", "keep"):
    cases += [(f"{kind}: missing file", [kind, missing, out], ["missing.csv", "cannot read"]),
              (f"{kind}: a directory", [kind, d, out], [d, "cannot read"]),
              (f"{kind}: a binary file", [kind, binary, out], ["binary.csv", "not a text file"]),
              (f"{kind}: not a trajectory", [kind, garbage, out], ["garbage.csv", "not a massx"]),
              (f"{kind}: output directory missing", [kind, traj if kind != "keep" else keep,
                                                     os.path.join(d, "nodir", "fig.png")], ["nodir", "does not exist"]),
              (f"{kind}: output is a directory", [kind, traj if kind != "keep" else keep, outdir],
               [outdir, "is a directory"]),
              (f"{kind}: wrong number of arguments", [kind, traj], [kind, "TRAJ.csv OUT.png"])]
for kind in ("exchange", "relative"):
    cases += [(f"{kind}: a row that is not numbers", [kind, bad_row, out], ["badrow.csv", "row 1"]),
              (f"{kind}: unknown frame", [kind, bad_frame, out], ["badframe.csv", "eci"])]
cases += [
    ("campaign: a trajectory without events", ["campaign", traj, out], ["traj.csv", "not a massx campaign"]),
    ("keep: an exchange trajectory", ["keep", traj, out], ["traj.csv", "campaign keep"]),
    ("keep: no box", ["keep", keep_nobox, out], ["keep-nobox.csv", "box"]),
    ("keep: a row that is not numbers", ["keep", keep_badrow, out], ["keep-badrow.csv", "row 1"]),
    ("keep: no rows", ["keep", keep_norows, out], ["keep-norows.csv", "no data rows"]),
    ("compare: missing file", ["compare", out, traj + "=a", missing + "=b"], ["missing.csv", "cannot read"]),
    ("compare: not a trajectory", ["compare", out, garbage], ["garbage.csv", "not a massx"]),
    ("compare: output directory missing", ["compare", os.path.join(d, "nodir", "f.png"), traj], ["nodir"]),
    ("compare: no trajectory", ["compare", out], ["compare OUT.png"]),
    ("sweep: --z misspelt", SWEEP[:-1] + ["dvnorm"], ["--z dvnorm", "did you mean dv_norm", "dv_norm"]),
    ("sweep: --z not a number", SWEEP[:-1] + ["dv"], ["--z dv", "dv_norm"]),
    ("sweep: --x misspelt", ["sweep", rows, out, "--x", "/payload/mas", "--z", "dv_norm"],
     ["--x /payload/mas", "/payload/mass", "/thrower/velocity/0"]),
    ("sweep: --y misspelt", ["sweep", rows, out, "--x", "/payload/mass", "--y", "/thrower/velocity/9", "--z",
                             "dv_norm"], ["--y /thrower/velocity/9", "/thrower/velocity/0"]),
    ("sweep: missing rows", ["sweep", missing] + SWEEP[2:], ["missing.csv", "cannot read"]),
    ("sweep: rows a directory", ["sweep", d] + SWEEP[2:], [d, "cannot read"]),
    ("sweep: rows binary", ["sweep", binary] + SWEEP[2:], ["binary.csv", "not a text file"]),
    ("sweep: rows not JSON", ["sweep", rows_notjson] + SWEEP[2:], ["rows-bad.jsonl", "line 2", "not JSON"]),
    ("sweep: rows without values", ["sweep", rows_novalues] + SWEEP[2:], ["rows-novalues.jsonl", "line 1"]),
    ("sweep: no rows", ["sweep", rows_empty] + SWEEP[2:], ["rows-empty.jsonl", "no rows"]),
    ("sweep: missing grid", SWEEP + ["--grid", missing], ["grid", "missing.csv", "cannot read"]),
    ("sweep: grid not JSON", SWEEP + ["--grid", grid_notjson], ["grid-bad.json", "not JSON"]),
    ("sweep: grid without axes", SWEEP + ["--grid", grid_noaxes], ["grid-noaxes.json", "not a massx sweep grid"]),
    ("sweep: grid's base missing", SWEEP + ["--grid", grid_nobase], ["grid-nobase.json", "nowhere.json"]),
    ("sweep: grid's unknown frame", SWEEP + ["--grid", grid_frame], ["grid-frame.json", "eci"]),
    ("sweep: unknown --frame", SWEEP + ["--frame", "eci"], ["--frame", "eci"]),
    ("sweep: output directory missing", SWEEP[:2] + [os.path.join(d, "nodir", "f.png")] + SWEEP[3:], ["nodir"]),
    ("sweep: no --z", SWEEP[:-2], ["--z RESULT"]),
    ("sweep: no output", SWEEP[:2] + SWEEP[3:], ["sweep ROWS.jsonl OUT.png"]),
    ("unknown kind", ["scatter", traj, out], ["scatter"]),
    ("no arguments", [], ["required"]),
]

for name, args, words in cases:
    before = set(os.listdir(outdir))
    p = subprocess.run([py, plot, *args], capture_output=True, text=True)
    err = p.stderr
    lines = err.splitlines()
    check(name + ": exit 2", p.returncode == 2, f"exit {p.returncode}, stderr {err!r}")
    check(name + ": no traceback", "Traceback" not in err, err)
    check(name + ": one line 'plot.py: error: ...'", len(lines) == 1 and lines[0].startswith("plot.py: error: "),
          repr(err))
    for w in words:
        check(name + f": names {w!r}", w in err, repr(err))
    check(name + ": nothing written", set(os.listdir(outdir)) == before and not os.path.exists(out),
          f"{sorted(set(os.listdir(outdir)) - before)}")
    check(name + ": stdout empty", p.stdout == "", repr(p.stdout))
    for f in set(os.listdir(outdir)) - before:  # a failure is this case's, not the next ones'
        os.remove(os.path.join(outdir, f))

# The figures' content, through the module (save() captured instead of writing a PNG).
spec = importlib.util.spec_from_file_location("plot", plot)
mod = importlib.util.module_from_spec(spec)
spec.loader.exec_module(mod)
figs = []
mod.save = lambda fig, o: figs.append(fig)

mod.plot_keep(keep, out, None)
fig = figs.pop()
axes = fig.axes[:3]
lo, hi = axes[0].get_ylim()
top = max(a for _, a, _, _ in keep_rows)
check("keep: the y-limits hold every sample", lo <= min(a for _, a, _, _ in keep_rows) and hi >= top,
      f"ylim {lo, hi}, data up to {top}")
reds = [c for c in axes[0].collections if len(c.get_offsets())]
n_out = sum(1 for _, a, _, _ in keep_rows if not -100 <= a <= 100)
check("keep: the samples outside the box in red", len(reds) == 1 and len(reds[0].get_offsets()) == n_out
      and tuple(reds[0].get_facecolor()[0][:3]) == (1.0, 0.0, 0.0), f"{[len(c.get_offsets()) for c in reds]} vs {n_out}")
check("keep: no violation mark where the data are inside", not [c for c in axes[1].collections if len(c.get_offsets())])
legends = fig.legends
check("keep: one legend, naming 'outside the box'", len(legends) == 1 and
      "outside the box" in [t.get_text() for t in legends[0].get_texts()], str(legends))
fig.canvas.draw()
r = fig.canvas.get_renderer()
lb = legends[0].get_window_extent(r)
check("keep: the legend overlaps no panel", all(not lb.overlaps(ax.get_window_extent(r)) for ax in axes),
      f"legend {lb}")
check("keep: no legend inside a panel", all(ax.get_legend() is None for ax in axes))

for frame, ptr, label in (("paper", "/thrower/velocity/0", "thrower velocity, along-track x [m/s]"),
                          ("paper", "/catcher/position/2", "catcher position, radial z [m]"),
                          ("rsw", "/thrower/velocity/0", "thrower velocity, radial x [m/s]"),
                          ("rsw", "/thrower/position/2", "thrower position, orbit normal z [m]"),
                          ("lvlh", "/thrower/position/1", "thrower position, \u2212orbit normal y [m]"),
                          ("lvlh", "/thrower/position/2", "thrower position, towards Earth z [m]"),
                          (None, "/thrower/velocity/1", "thrower velocity, component y [m/s]")):
    got = mod.quantity(ptr, frame=frame)
    check(f"sweep label of {ptr} in {frame}", got == label, f"{got!r} != {label!r}")

check("geometric: logspace detected", mod.geometric([0.2 * 25 ** (k / 24) for k in range(25)]))
check("geometric: linspace is not log", not mod.geometric([1.0 + k for k in range(25)]))
check("geometric: two values are not log", not mod.geometric([1.0, 10.0]))
lin_rows = write("rows-lin.jsonl", "".join(json.dumps(
    {"index": i, "values": {"/payload/mass": 0.5 + i}, "status": "ok", "results": {"dv_norm": 1.0 + i}}) + "\n"
    for i in range(5)))
grid_log = write("grid-log.json", json.dumps({"base": {"frame": "rsw"},
                                              "axes": [{"pointer": "/payload/mass", "logspace": [0.5, 4.5, 5]}]}))
mod.plot_sweep(lin_rows, out, "/payload/mass", None, "dv_norm", None)
check("sweep: evenly spaced values drawn linear", figs.pop().axes[0].get_xscale() == "linear")
mod.plot_sweep(lin_rows, out, "/payload/mass", None, "dv_norm", None, grid=grid_log)
check("sweep: a logspace axis of the grid drawn log", figs.pop().axes[0].get_xscale() == "log")
mod.plot_sweep(rows, out, "/payload/mass", "/thrower/velocity/0", "dv_norm", None, grid=grid_log)
f = figs.pop()
check("sweep: geometric values drawn log, the frame from the grid",
      f.axes[0].get_xscale() == "log" and f.axes[0].get_ylabel() == "thrower velocity, radial x [m/s]",
      f"{f.axes[0].get_xscale()} {f.axes[0].get_ylabel()!r}")

import shutil  # noqa: E402
shutil.rmtree(d, ignore_errors=True)
print(f"{passed} passed, {len(failures)} failed")
sys.exit(1 if failures else 0)

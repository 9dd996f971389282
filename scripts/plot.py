#!/usr/bin/env python3
"""Figures from massx trajectory files (CSV from --trajectory), like the paper's.

  plot.py exchange TRAJ.csv OUT.png [--title T]  bodies during the exchange (Figs. 3, 5, 7-10)
  plot.py relative TRAJ.csv OUT.png [--title T]  relative trajectory afterwards (Figs. 4, 6)
  plot.py compare OUT.png TRAJ.csv[=LABEL] ...    relative orbits with projections (Fig. 11)
  plot.py keep TRAJ.csv OUT.png [--title T]      a campaign keep: the three components of the
                                                  relative position against time, the box and
                                                  the exchanges marked; all of the data shown,
                                                  samples outside the box in red
  plot.py sweep ROWS.jsonl OUT.png --x POINTER [--y POINTER] --z RESULT [--grid GRID.json]
          [--frame paper|rsw|lvlh] [--title T]    a result of a sweep: a colour map over two
                                                  axes, a line over one

Trajectories are drawn as 2-D projections with equal scales, along-track against radial and
along-track against cross-track, named by direction with the file's frame and units, with the
throw and catch marked; a 3-D view with equal scaling is the extra panel. Sweep axes are named
by their quantity and unit, a vector's component by its direction in the scenario's frame (from
--grid's base scenario, or --frame); a grid's logspace axis (or, without --grid, values evenly
spaced in log) is drawn in log. Bad input (a missing or unreadable file, an unknown column or
pointer, an output that cannot be written) is one line "plot.py: error: ..." and exit 2, with
nothing written.
Needs matplotlib (Debian: python3-matplotlib).
"""
import argparse
import csv
import re
import sys
import textwrap

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.ticker import MaxNLocator  # noqa: E402

SIZE = (10, 7.5)  # inches; at 120 dpi: 1200 x 900 pixels
DPI = 120
COLOURS = {"thrower": "tab:blue", "payload": "tab:red", "catcher": "tab:green", "relative": "tab:purple"}


class UserError(Exception):
    """Bad input (a file, an option): main prints "plot.py: error: MESSAGE" and exits 2."""


def fail(msg):
    raise UserError(msg)


def read_lines(path, what="file"):
    """The lines of a text file; a missing, unreadable or binary file is a UserError naming it."""
    try:
        with open(path, encoding="utf-8") as f:
            return f.readlines()
    except OSError as e:
        fail(f"{what} {path}: cannot read it: {e.strerror or e}")
    except UnicodeDecodeError:
        fail(f"{what} {path}: not a text file")


def check_out(out):
    """Refuses an output path that cannot be written, before anything is computed."""
    import os
    d = os.path.dirname(os.path.abspath(out))
    if os.path.isdir(out):
        fail(f"output {out}: is a directory")
    if not os.path.isdir(d):
        fail(f"output {out}: directory {d} does not exist")
    if not os.access(d, os.W_OK):
        fail(f"output {out}: directory {d} is not writable")


def save(fig, out):
    """Writes the PNG to a temporary file beside `out` and renames it into place."""
    import os
    tmp = f"{out}.tmp.{os.getpid()}.png"
    try:
        fig.savefig(tmp, dpi=DPI)
        os.replace(tmp, out)
    except OSError as e:
        fail(f"output {out}: cannot write it: {e.strerror or e}")
    finally:
        if os.path.exists(tmp):
            os.remove(tmp)


def read(path):
    meta, rows = {"frame": "paper"}, []
    lines = read_lines(path, "trajectory")
    for line in lines:
        if line.startswith("#"):
            m = re.search(r"frame (\w+)", line)
            if m:
                meta["frame"] = m.group(1)
            m = re.search(r"scenario (\S+?);", line)
            if m:
                meta["scenario"] = m.group(1)
            m = re.search(r"t_e = ([-0-9.eE+]+) s, catch t_m = ([-0-9.eE+]+) s", line)
            if m:
                meta["t_e"], meta["t_m"] = float(m.group(1)), float(m.group(2))
            # a campaign's events: "X throws at T s, Y catches at T s; ..."
            ev = re.findall(r"(\w+) throws at ([-0-9.eE+]+) s, (\w+) catches at ([-0-9.eE+]+) s", line)
            if ev:
                meta["campaign"] = [(a, float(te), b, float(tm)) for a, te, b, tm in ev]
                meta["t_e"], meta["t_m"] = meta["campaign"][0][1], meta["campaign"][0][3]
    body = [l for l in lines if not l.startswith("#")]
    for n, r in enumerate(csv.DictReader(body)):
        try:
            rows.append({"t": float(r["t"]), "body": r["body"],
                         "p": (float(r["x"]), float(r["y"]), float(r["z"]))})
        except (KeyError, TypeError, ValueError):
            fail(f"trajectory {path}: not a massx trajectory file (data row {n + 1} is not t,body,x,y,z,...)")
    if not rows or "t_e" not in meta:
        fail(f"trajectory {path}: not a massx trajectory file (no rows or no throw and catch times)")
    if meta["frame"] not in DIRECTIONS:
        fail(f"trajectory {path}: unknown frame '{meta['frame']}' (known: {', '.join(DIRECTIONS)})")
    return meta, rows


def series(rows, body, t_max=None, t_min=None):
    pts = [r for r in rows if r["body"] == body and (t_max is None or r["t"] <= t_max)
           and (t_min is None or r["t"] >= t_min)]
    return [p["p"][0] for p in pts], [p["p"][1] for p in pts], [p["p"][2] for p in pts]


# Each frame's columns x, y, z as directions: (column, sign) of along-track, cross-track (along
# the orbit normal) and radial (away from Earth); docs/cli.md "Frames".
DIRECTIONS = {"paper": {"along": (0, 1), "cross": (1, 1), "radial": (2, 1)},
              "rsw": {"along": (1, 1), "cross": (2, 1), "radial": (0, 1)},
              "qsw": {"along": (1, 1), "cross": (2, 1), "radial": (0, 1)},
              "lvlh": {"along": (0, 1), "cross": (1, -1), "radial": (2, -1)}}
NAMES = {"along": "along-track", "cross": "cross-track (orbit normal)", "radial": "radial (away from Earth)"}


def axis_label(frame, d):
    col, sign = DIRECTIONS[frame][d]
    return f"{NAMES[d]} [m]  ({'-' if sign < 0 else ''}{'xyz'[col]}, {frame} frame)"


def directions(frame, xyz):
    """(along, cross, radial) lists from a series' x, y, z lists."""
    out = []
    for d in ("along", "cross", "radial"):
        col, sign = DIRECTIONS[frame][d]
        out.append([sign * v for v in xyz[col]])
    return out


def at(rows, body, t):
    best = min((r for r in rows if r["body"] == body), key=lambda r: abs(r["t"] - t))
    return best["p"]


def views(title):
    """The figure: along-track against radial and against cross-track (2-D, equal scales),
    and a 3-D view with equal scaling as an extra."""
    fig = plt.figure(figsize=SIZE)
    gs = fig.add_gridspec(2, 2, width_ratios=[1.25, 1])
    ar = fig.add_subplot(gs[0, 0])
    ac = fig.add_subplot(gs[1, 0])
    a3 = fig.add_subplot(gs[:, 1], projection="3d")
    fig.suptitle(title, fontsize=11)
    return fig, ar, ac, a3


def draw(axes, frame, xyz, **kw):
    ar, ac, a3 = axes
    al, cr, ra = directions(frame, xyz)
    ar.plot(al, ra, **kw)
    kw2 = dict(kw)
    kw2.pop("label", None)
    ac.plot(al, cr, **kw2)
    a3.plot(al, cr, ra, **kw2)


def mark(axes, frame, p, **kw):
    ar, ac, a3 = axes
    al, cr, ra = directions(frame, [[p[0]], [p[1]], [p[2]]])
    ar.scatter(al, ra, **kw)
    kw2 = dict(kw)
    kw2.pop("label", None)
    ac.scatter(al, cr, **kw2)
    a3.scatter(al, cr, ra, **kw2)


def finish(fig, axes, frame, out):
    ar, ac, a3 = axes
    ar.set_xlabel(axis_label(frame, "along"), fontsize=8)
    ar.set_ylabel(axis_label(frame, "radial"), fontsize=8)
    ac.set_xlabel(axis_label(frame, "along"), fontsize=8)
    ac.set_ylabel(axis_label(frame, "cross"), fontsize=8)
    for ax in (ar, ac):
        ax.set_aspect("equal", adjustable="datalim")
        ax.grid(True, alpha=0.3)
        ax.tick_params(labelsize=8)
    a3.set_xlabel("along-track [m]", fontsize=8, labelpad=10)
    a3.set_ylabel("cross-track [m]", fontsize=8, labelpad=10)
    a3.set_zlabel("radial [m]", fontsize=8, labelpad=10)
    a3.tick_params(labelsize=7)
    # equal scaling in 3-D: the box's sides in proportion to the data's ranges
    spans = [max(1e-9, hi - lo) for lo, hi in (a3.get_xlim3d(), a3.get_ylim3d(), a3.get_zlim3d())]
    a3.set_box_aspect(spans, zoom=0.7)  # room for the tick and axis labels inside the panel
    for axis, span in zip((a3.xaxis, a3.yaxis, a3.zaxis), spans):
        # a short side (equal scales make it short) gets few ticks, so its labels do not overlap
        axis.set_major_locator(MaxNLocator(max(2, min(4, round(4 * span / max(spans))))))
    a3.set_title("3-D view (equal scales)", fontsize=8)
    fig.tight_layout()
    # the legend in the free space under the 3-D view, where it covers no curve or marker
    handles, labels = ar.get_legend_handles_labels()
    fig.legend(handles, labels, loc="lower center", bbox_to_anchor=(0.78, 0.06), fontsize=8)
    save(fig, out)


def plot_exchange(path, out, title):
    meta, rows = read(path)
    frame = meta["frame"]
    fig, *axes = views(title or f"{meta.get('scenario', '')}: the exchange, and one period after the catch")
    te, tm = meta["t_e"], meta["t_m"]
    draw(axes, frame, series(rows, "thrower", t_max=te), color=COLOURS["thrower"], ls="--", label="thrower before the throw")
    draw(axes, frame, series(rows, "thrower", t_min=te), color=COLOURS["thrower"], label="thrower after the throw")
    draw(axes, frame, series(rows, "payload"), color=COLOURS["payload"], lw=2, label="payload")
    draw(axes, frame, series(rows, "catcher", t_max=tm), color=COLOURS["catcher"], ls="--", label="catcher before the catch")
    draw(axes, frame, series(rows, "catcher", t_min=tm), color=COLOURS["catcher"], label="catcher after the catch")
    mark(axes, frame, at(rows, "payload", te), color="black", marker="^", s=50, label=f"throw, t_e = {te:.1f} s", zorder=5)
    mark(axes, frame, at(rows, "payload", tm), color="black", marker="o", s=50, label=f"catch, t_m = {tm:.1f} s", zorder=5)
    finish(fig, axes, frame, out)


def plot_relative(path, out, title):
    meta, rows = read(path)
    frame = meta["frame"]
    fig, *axes = views(title or f"{meta.get('scenario', '')}: relative trajectory after the exchange (one period)")
    xyz = series(rows, "relative")
    draw(axes, frame, xyz, color=COLOURS["relative"], lw=2, label="thrower relative to the catcher, after the catch")
    mark(axes, frame, (xyz[0][0], xyz[1][0], xyz[2][0]), color="black", marker="o", s=50,
         label=f"catch, t_m = {meta['t_m']:.1f} s", zorder=5)
    mark(axes, frame, (0, 0, 0), color=COLOURS["catcher"], marker="s", s=40, label="catcher", zorder=5)
    finish(fig, axes, frame, out)


def plot_campaign(path, out, title):
    """A campaign's relative orbit (thrower - catcher), piece by piece: during each flight
    (thin, dashed) and after each catch (the last piece: one period after the final catch)."""
    meta, rows = read(path)
    if "campaign" not in meta:
        fail(f"trajectory {path}: not a massx campaign trajectory (no 'throws at ... catches at' events)")
    frame = meta["frame"]
    ev = meta["campaign"]
    fig, *axes = views(title or f"{meta.get('scenario', '')}: the relative orbit through the campaign")
    cmap = ["tab:blue", "tab:orange", "tab:green", "tab:red", "tab:purple", "tab:brown"]
    t_end = max(r["t"] for r in rows if r["body"] == "relative")
    first = series(rows, "relative", t_max=ev[0][1])
    if len(first[0]) > 1:
        draw(axes, frame, first, color="grey", lw=1.5, label="before the first throw")
    for k, (a, te, b, tm) in enumerate(ev):
        c = cmap[k % len(cmap)]
        draw(axes, frame, series(rows, "relative", t_min=te, t_max=tm), color=c, lw=1, ls="--",
             label=f"exchange {k + 1}: flight, {a} to {b}")
        nxt = ev[k + 1][1] if k + 1 < len(ev) else t_end
        last = k + 1 == len(ev)
        draw(axes, frame, series(rows, "relative", t_min=tm, t_max=nxt), color=c, lw=2.5 if last else 1.5,
             label=f"after exchange {k + 1}" + (" (one period: the final orbit)" if last else ""))
        at = lambda t: min((r for r in rows if r["body"] == "relative"), key=lambda r: abs(r["t"] - t))["p"]
        mark(axes, frame, at(te), color=c, marker="^", s=40, zorder=5, label=f"throw {k + 1}, t = {te:.0f} s")
        mark(axes, frame, at(tm), color=c, marker="o", s=40, zorder=5, label=f"catch {k + 1}, t = {tm:.0f} s")
    mark(axes, frame, (0, 0, 0), color="black", marker="s", s=30, label="catcher", zorder=5)
    finish(fig, axes, frame, out)


def plot_keep(path, out, title):
    """A keep (massx campaign with goal keep, --trajectory): along-track, cross-track and radial
    separation against time in days, the box's limits dashed, every throw marked. The y-limits
    hold all of the data and the box; samples outside the box are red; the legend sits above
    the panels, outside the data."""
    lines = read_lines(path, "trajectory")
    head = "".join(l for l in lines if l.startswith("#"))
    if "campaign keep trajectory" not in head:
        fail(f"trajectory {path}: not a massx campaign keep trajectory (no 'campaign keep trajectory' header)")
    scenario = re.search(r"of scenario (\S+?):", head)
    box = {k: (float(a), float(b)) for k, a, b in
           re.findall(r"(along_track|cross_track|radial) \[([-0-9.eE+]+), ([-0-9.eE+]+)\]", head)}
    ev = [(a, float(te), b, float(tm)) for a, te, b, tm in
          re.findall(r"(\w+) throws at ([-0-9.eE+]+) s, (\w+) catches at ([-0-9.eE+]+) s", head)]
    keys = ["along_track", "cross_track", "radial"]
    if len(box) != 3:
        fail(f"trajectory {path}: not a massx campaign keep trajectory (the header names no box)")
    data = {k: [] for k in ["t"] + keys}
    for n, r in enumerate(csv.DictReader(l for l in lines if not l.startswith("#"))):
        try:
            for k in data:
                data[k].append(float(r[k]))
        except (KeyError, TypeError, ValueError):
            fail(f"trajectory {path}: data row {n + 1} is not t,along_track,cross_track,radial")
    if not data["t"]:
        fail(f"trajectory {path}: no data rows")
    days = [t / 86400.0 for t in data["t"]]
    fig, axes = plt.subplots(3, 1, figsize=SIZE, sharex=True, gridspec_kw={"height_ratios": [2, 1, 1]})
    names = {"along_track": "along-track", "cross_track": "cross-track", "radial": "radial"}
    outside_any = False
    for ax, key in zip(axes, keys):
        vals = data[key]
        ax.plot(days, vals, color="tab:purple", lw=0.6)
        lo, hi = box[key]
        for v in (lo, hi):
            ax.axhline(v, color="tab:red", ls="--", lw=1.2)
        out_d = [d for d, v in zip(days, vals) if v < lo or v > hi]
        out_v = [v for v in vals if v < lo or v > hi]
        if out_v:
            outside_any = True
            ax.scatter(out_d, out_v, color="red", s=6, zorder=4)
        ax.set_ylabel(f"{names[key]} [m]")
        # all of the data and the box, with a margin
        top, bottom = max(hi, max(vals)), min(lo, min(vals))
        pad = 0.08 * (top - bottom or 1.0)
        ax.set_ylim(bottom - pad, top + pad)
        for k, (a, te, b, tm) in enumerate(ev):
            ax.axvline(te / 86400.0, color="tab:blue" if a == "thrower" else "tab:green", lw=0.8, alpha=0.7)
        ax.grid(True, alpha=0.3)
    handles = [plt.Line2D([], [], color="tab:purple", lw=0.6, label="thrower about the catcher"),
               plt.Line2D([], [], color="tab:red", ls="--", label="box"),
               plt.Line2D([], [], color="tab:blue", label="throw: thrower to catcher"),
               plt.Line2D([], [], color="tab:green", label="throw: catcher to thrower")]
    if outside_any:
        handles.append(plt.Line2D([], [], color="red", marker="o", ls="", ms=4, label="outside the box"))
    axes[-1].set_xlabel("time [days]")
    name = scenario.group(1) if scenario else ""
    fig.suptitle(textwrap.fill(title or f"{name}: the thrower about the catcher (catcher's frame), "
                               f"{len(ev)} exchanges", 80), fontsize=11)
    # the legend in its own strip between the title and the panels, covering no data
    fig.tight_layout(rect=(0, 0, 1, 0.91))
    fig.legend(handles=handles, loc="upper center", bbox_to_anchor=(0.5, 0.94), ncol=len(handles), fontsize=8,
               frameon=False)
    save(fig, out)


def plot_compare(out, specs, title):
    fig, *axes = views(title or "relative trajectories after the exchange")
    frame = "paper"
    cmap = ["tab:blue", "tab:orange", "tab:green", "tab:red", "tab:purple"]
    for i, spec in enumerate(specs):
        path, _, label = spec.partition("=")
        meta, rows = read(path)
        frame = meta["frame"]
        draw(axes, frame, series(rows, "relative"), color=cmap[i % len(cmap)], lw=2,
             label=label or meta.get("scenario", path))
    mark(axes, frame, (0, 0, 0), color="black", marker="s", s=30, label="catcher", zorder=5)
    finish(fig, axes, frame, out)


# Sweep axes and results by name and unit: JSON pointers of a scenario and result keys.
POINTER_UNITS = [(r"^/payload/mass$", "payload mass", "kg"), (r"^/(thrower|catcher)/mass$", "{0} mass", "kg"),
                 (r"^/(thrower|catcher)/position/(\d)$", "{0} position, {1}", "m"),
                 (r"^/(thrower|catcher)/velocity/(\d)$", "{0} velocity, {1}", "m/s"),
                 (r"^/orbit/mean_motion$", "mean motion", "1/s"), (r"^/orbit/radius$", "orbit radius", "m"),
                 (r"^/orbit/inclination_deg$", "inclination", "deg"), (r"^/orbit/raan_deg$", "RAAN", "deg"),
                 (r"^/orbit/arg_latitude_deg$", "argument of latitude at the epoch", "deg"),
                 (r"^/epoch$", "epoch", "s"), (r"^/throw/(t_e|t_m)$", "{0}", "s"),
                 (r"^/errors/capture_radius$", "capture radius", "m")]
RESULT_UNITS = {"t_e": ("throw time t_e", "s"), "t_m": ("catch time t_m", "s"), "flight_time": ("flight time", "s"),
                "dv_norm": ("|dv|, the throw speed", "m/s"), "thrower_dv_norm": ("thrower's velocity change", "m/s"),
                "catcher_dv_norm": ("catcher's velocity change", "m/s"),
                "min_distance": ("closest thrower-catcher approach", "m"),
                "min_radial_cross_track": ("radial/cross-track minimum (passive safety)", "m"),
                "relative_A": ("relative orbit A", "m"), "relative_B": ("relative orbit B", "m"),
                "drift_per_rev": ("drift", "m/rev"), "relative_C1": ("relative C1", "m"),
                "truth_miss_norm": ("miss in truth", "m"), "truth_drift_per_rev": ("drift in truth", "m/rev"),
                "retarget_miss_norm": ("re-targeted miss", "m"), "retarget_dv_change_norm": ("re-targeting's dv change", "m/s"),
                "capture_probability": ("capture probability", "1"),
                "timing_max_error_linear": ("timing error bound", "s")}


# The scenario frames' axes x, y, z by direction (docs/cli.md "Frames").
FRAME_AXES = {"paper": ("along-track", "orbit normal", "radial"),
              "rsw": ("radial", "along-track", "orbit normal"),
              "qsw": ("radial", "along-track", "orbit normal"),
              "lvlh": ("along-track", "\u2212orbit normal", "towards Earth")}


def component(i, frame):
    """A vector's component i by its direction in the scenario's frame: "along-track x"; with
    no frame known (no --grid, no --frame), "component x"."""
    axis = "xyz"[i]
    return f"{FRAME_AXES[frame][i]} {axis}" if frame else f"component {axis}"


def quantity(name, value_unit=None, frame=None):
    """"name [unit]" of a sweep pointer or result key (the key itself when unknown)."""
    for rx, label, unit in POINTER_UNITS:
        m = re.match(rx, name)
        if m:
            groups = [component(int(g), frame) if g.isdigit() and int(g) < 3 else g for g in m.groups()]
            return f"{label.format(*groups)} [{unit}]"
    if name in RESULT_UNITS:
        label, unit = RESULT_UNITS[name]
        return f"{label} [{unit}]"
    if name == "value" and value_unit:
        return f"objective [{value_unit}]"
    return name


def geometric(vals):
    """Whether sorted positive values are evenly spaced in their logarithm (a logspace axis) and
    not evenly spaced (a linspace axis): at least 3 values, ratios equal to 1e-6."""
    import math
    if len(vals) < 3 or vals[0] <= 0:
        return False
    logs = [math.log(v) for v in vals]
    steps = [b - a for a, b in zip(logs, logs[1:])]
    diffs = [b - a for a, b in zip(vals, vals[1:])]
    even_log = max(steps) - min(steps) <= 1e-6 * max(abs(s) for s in steps)
    even_lin = max(diffs) - min(diffs) <= 1e-6 * max(abs(d) for d in diffs)
    return even_log and not even_lin


def read_grid(path):
    """The frame of a sweep grid's base scenario and the pointers of its logspace axes."""
    import json
    import os
    try:
        grid = json.loads("".join(read_lines(path, "grid")))
    except json.JSONDecodeError as e:
        fail(f"grid {path}: not JSON ({e.msg} at line {e.lineno})")
    if not isinstance(grid, dict) or "axes" not in grid or "base" not in grid:
        fail(f"grid {path}: not a massx sweep grid (no 'base' and 'axes')")
    base = grid["base"]
    if isinstance(base, str):
        bpath = base if os.path.isabs(base) else os.path.join(os.path.dirname(os.path.abspath(path)), base)
        try:
            base = json.loads("".join(read_lines(bpath, f"grid {path}: base scenario")))
        except json.JSONDecodeError as e:
            fail(f"grid {path}: base scenario {bpath}: not JSON ({e.msg} at line {e.lineno})")
    frame = base.get("frame", "paper") if isinstance(base, dict) else "paper"
    if frame not in FRAME_AXES:
        fail(f"grid {path}: unknown frame '{frame}' (known: {', '.join(FRAME_AXES)})")
    logs = set()

    def walk(axes):
        for ax in axes if isinstance(axes, list) else []:
            if isinstance(ax, dict) and "zip" in ax:
                walk(ax["zip"])
            elif isinstance(ax, dict) and "logspace" in ax:
                logs.add(ax.get("pointer"))
    walk(grid["axes"])
    return frame, logs


def read_rows(path):
    """A sweep's JSONL rows; a file that is not one is a UserError naming the line."""
    import json
    rows = []
    for n, line in enumerate(read_lines(path, "rows"), 1):
        if not line.strip():
            continue
        try:
            r = json.loads(line)
        except json.JSONDecodeError as e:
            fail(f"rows {path}: line {n} is not JSON ({e.msg}); plot.py reads massx sweep's JSONL rows")
        if not isinstance(r, dict) or not isinstance(r.get("values"), dict):
            fail(f"rows {path}: line {n} is not a massx sweep row (no 'values')")
        rows.append(r)
    if not rows:
        fail(f"rows {path}: no rows")
    return rows


def is_number(v):
    return isinstance(v, (int, float)) and not isinstance(v, bool)


def plot_sweep(path, out, x, y, z, title, grid=None, frame=None):
    from matplotlib.ticker import LogLocator, ScalarFormatter
    rows = read_rows(path)
    logs = set()
    if grid:
        gframe, logs = read_grid(grid)
        frame = frame or gframe
    # every name is checked against the rows before anything is drawn
    pointers = sorted({k for r in rows for k, v in r["values"].items() if is_number(v)})
    results = sorted({k for r in rows for k, v in (r.get("results") or {}).items() if is_number(v)})
    def nearest(name, names):
        import difflib
        close = difflib.get_close_matches(name, names, n=1)
        return f"did you mean {close[0]}? " if close else ""
    for opt, name in (("--x", x), ("--y", y)):
        if name is not None and name not in pointers:
            fail(f"{opt} {name}: not an axis of {path} ({nearest(name, pointers)}its axes: {', '.join(pointers)})")
    if z not in results:
        fail(f"--z {z}: not a numeric result of {path} ({nearest(z, results)}its results: "
             f"{', '.join(results) or 'none'})")
    xs = sorted({r["values"][x] for r in rows if is_number(r["values"].get(x))})
    fig, ax = plt.subplots(figsize=SIZE)
    ok = [r for r in rows if r.get("status") == "ok" and is_number((r.get("results") or {}).get(z))]
    bad = [r for r in rows if r.get("status") != "ok"]
    log_x = x in logs or geometric(xs)
    if y is None or len({r["values"].get(y) for r in rows}) <= 1:
        # one axis: a line
        pts = sorted((r["values"][x], r["results"][z]) for r in ok)
        ax.plot([p[0] for p in pts], [p[1] for p in pts], marker=".", color="tab:blue")
        for r in bad:
            ax.axvline(r["values"][x], color="red", lw=0.6, alpha=0.5)
        ax.set_ylabel(quantity(z, frame=frame))
        if bad:
            ax.plot([], [], color="red", lw=0.6, label="no solution or error")
            ax.legend(fontsize=8)
        ax.grid(True, alpha=0.3)
        y = None
    else:
        ys = sorted({r["values"][y] for r in rows if is_number(r["values"].get(y))})
        grid_z = [[float("nan")] * len(xs) for _ in ys]
        for r in ok:
            grid_z[ys.index(r["values"][y])][xs.index(r["values"][x])] = r["results"][z]
        m = ax.pcolormesh(xs, ys, grid_z, shading="nearest", cmap="viridis")
        fig.colorbar(m, ax=ax, label=quantity(z, frame=frame))
        if bad:
            ax.scatter([r["values"][x] for r in bad], [r["values"][y] for r in bad], marker="x", color="red",
                       label="no solution or error")
            ax.legend(loc="upper right", fontsize=8)
        ax.set_ylabel(quantity(y, frame=frame))
        if y in logs or geometric(ys):
            ax.set_yscale("log")
            ax.yaxis.set_major_locator(LogLocator(base=10, subs=(1.0, 2.0, 5.0)))
            ax.yaxis.set_major_formatter(ScalarFormatter())
    ax.set_xlabel(quantity(x, frame=frame))
    if log_x:
        ax.set_xscale("log")
        ax.xaxis.set_major_locator(LogLocator(base=10, subs=(1.0, 2.0, 5.0)))
        ax.xaxis.set_major_formatter(ScalarFormatter())
    # a long title is wrapped to the axes' width, never clipped at the figure's edges
    ax.set_title(textwrap.fill(title or f"{quantity(z, frame=frame)} over {quantity(x, frame=frame)}"
                               + (f" and {quantity(y, frame=frame)}" if y else ""), 70), fontsize=10)
    fig.tight_layout()
    save(fig, out)


class Parser(argparse.ArgumentParser):
    def error(self, message):
        """A usage error in one line: "plot.py: error: ...", exit 2."""
        sys.stderr.write(f"plot.py: error: {message} (plot.py --help for usage)\n")
        sys.exit(2)


def main():
    ap = Parser(prog="plot.py", description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("kind", choices=["exchange", "relative", "compare", "sweep", "campaign", "keep"])
    ap.add_argument("args", nargs="+")
    ap.add_argument("--title", default=None)
    ap.add_argument("--x", help="sweep: JSON pointer on the horizontal axis")
    ap.add_argument("--y", help="sweep: JSON pointer on the vertical axis (none: a line over --x)")
    ap.add_argument("--z", help="sweep: result key shown in colour")
    ap.add_argument("--grid", help="sweep: the grid file of the rows, for the scenario's frame and its "
                    "logspace axes (without it: log axes where the values are evenly spaced in log)")
    ap.add_argument("--frame", choices=sorted(FRAME_AXES), help="sweep: the scenario's frame (default: the "
                    "grid's base scenario's; with neither, components are named x, y, z only)")
    a = ap.parse_args()
    try:
        if a.kind == "sweep":
            if len(a.args) != 2 or not (a.x and a.z):
                ap.error("sweep ROWS.jsonl OUT.png --x POINTER [--y POINTER] --z RESULT [--grid GRID.json]")
            check_out(a.args[1])
            plot_sweep(a.args[0], a.args[1], a.x, a.y, a.z, a.title, a.grid, a.frame)
        elif a.kind == "compare":
            if len(a.args) < 2:
                ap.error("compare OUT.png TRAJ.csv[=LABEL] ...")
            check_out(a.args[0])
            plot_compare(a.args[0], a.args[1:], a.title)
        else:
            if len(a.args) != 2:
                ap.error(f"{a.kind} TRAJ.csv OUT.png")
            check_out(a.args[1])
            {"exchange": plot_exchange, "relative": plot_relative, "campaign": plot_campaign,
             "keep": plot_keep}[a.kind](a.args[0], a.args[1], a.title)
    except UserError as e:
        sys.stderr.write(f"plot.py: error: {e}\n")
        sys.exit(2)


if __name__ == "__main__":
    main()

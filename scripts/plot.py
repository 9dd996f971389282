#!/usr/bin/env python3
"""Figures from massx trajectory files (CSV from --trajectory), like the paper's.

  plot.py exchange TRAJ.csv OUT.png [--title T]  bodies during the exchange (Figs. 3, 5, 7-10)
  plot.py relative TRAJ.csv OUT.png [--title T]  relative trajectory afterwards (Figs. 4, 6)
  plot.py compare OUT.png TRAJ.csv[=LABEL] ...    relative orbits with projections (Fig. 11)
  plot.py keep TRAJ.csv OUT.png [--title T]      a campaign keep: the three components of the
                                                  relative position against time, the box and
                                                  the exchanges marked
  plot.py sweep ROWS.jsonl OUT.png --x POINTER [--y POINTER] --z RESULT [--title T]
                                                  a result of a sweep: a colour map over two
                                                  axes, a line over one

Trajectories are drawn as 2-D projections with equal scales, along-track against radial and
along-track against cross-track, named by direction with the file's frame and units, with the
throw and catch marked; a 3-D view with equal scaling is the extra panel. Sweep axes are named
by their quantity and unit.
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


def save(fig, out):
    """Writes the PNG to a temporary file beside `out` and renames it into place."""
    import os
    tmp = f"{out}.tmp.{os.getpid()}.png"
    try:
        fig.savefig(tmp, dpi=DPI)
        os.replace(tmp, out)
    finally:
        if os.path.exists(tmp):
            os.remove(tmp)


def read(path):
    meta, rows = {"frame": "paper"}, []
    with open(path) as f:
        lines = f.readlines()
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
    for r in csv.DictReader(body):
        rows.append({"t": float(r["t"]), "body": r["body"],
                     "p": (float(r["x"]), float(r["y"]), float(r["z"]))})
    if not rows or "t_e" not in meta:
        sys.exit(f"{path}: not a massx trajectory file")
    return meta, rows


def series(rows, body, t_max=None, t_min=None):
    pts = [r for r in rows if r["body"] == body and (t_max is None or r["t"] <= t_max)
           and (t_min is None or r["t"] >= t_min)]
    return [p["p"][0] for p in pts], [p["p"][1] for p in pts], [p["p"][2] for p in pts]


# Each frame's columns x, y, z as directions: (column, sign) of along-track, cross-track (along
# the orbit normal) and radial (away from Earth); README "Frames".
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
        sys.exit(f"{path}: not a massx campaign trajectory (no 'throws at ... catches at' events)")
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
    separation against time in days, the box's limits dashed, every throw marked."""
    with open(path) as f:
        lines = f.readlines()
    head = "".join(l for l in lines if l.startswith("#"))
    if "campaign keep trajectory" not in head:
        sys.exit(f"{path}: not a massx campaign keep trajectory")
    scenario = re.search(r"of scenario (\S+?):", head)
    box = {k: (float(a), float(b)) for k, a, b in
           re.findall(r"(along_track|cross_track|radial) \[([-0-9.eE+]+), ([-0-9.eE+]+)\]", head)}
    ev = [(a, float(te), b, float(tm)) for a, te, b, tm in
          re.findall(r"(\w+) throws at ([-0-9.eE+]+) s, (\w+) catches at ([-0-9.eE+]+) s", head)]
    rows = list(csv.DictReader(l for l in lines if not l.startswith("#")))
    if not rows or len(box) != 3:
        sys.exit(f"{path}: not a massx campaign keep trajectory")
    days = [float(r["t"]) / 86400.0 for r in rows]
    fig, axes = plt.subplots(3, 1, figsize=SIZE, sharex=True, gridspec_kw={"height_ratios": [2, 1, 1]})
    names = {"along_track": "along-track", "cross_track": "cross-track", "radial": "radial"}
    for ax, key in zip(axes, ["along_track", "cross_track", "radial"]):
        ax.plot(days, [float(r[key]) for r in rows], color="tab:purple", lw=0.6)
        lo, hi = box[key]
        for v in (lo, hi):
            ax.axhline(v, color="tab:red", ls="--", lw=1.2)
        ax.set_ylabel(f"{names[key]} [m]")
        ax.set_ylim(lo - 0.15 * (hi - lo), hi + 0.15 * (hi - lo))
        for k, (a, te, b, tm) in enumerate(ev):
            ax.axvline(te / 86400.0, color="tab:blue" if a == "thrower" else "tab:green", lw=0.8, alpha=0.7)
        ax.grid(True, alpha=0.3)
    axes[0].plot([], [], color="tab:red", ls="--", label="box")
    axes[0].plot([], [], color="tab:blue", label="throw: thrower to catcher")
    axes[0].plot([], [], color="tab:green", label="throw: catcher to thrower")
    axes[0].legend(loc="upper right", fontsize=8, ncol=3)
    axes[-1].set_xlabel("time [days]")
    name = scenario.group(1) if scenario else ""
    fig.suptitle(textwrap.fill(title or f"{name}: the thrower about the catcher (catcher's frame), "
                               f"{len(ev)} exchanges", 80), fontsize=11)
    fig.tight_layout()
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
                 (r"^/(thrower|catcher)/position/(\d)$", "{0}'s initial position, component {1}", "m"),
                 (r"^/(thrower|catcher)/velocity/(\d)$", "{0}'s initial velocity, component {1}", "m/s"),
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


def quantity(name, value_unit=None):
    """"name [unit]" of a sweep pointer or result key (the key itself when unknown)."""
    for rx, label, unit in POINTER_UNITS:
        m = re.match(rx, name)
        if m:
            # a vector's component by its axis name in the scenario's frame
            groups = [("xyz"[int(g)] + " (scenario frame)") if g.isdigit() and int(g) < 3 else g for g in m.groups()]
            return f"{label.format(*groups)} [{unit}]"
    if name in RESULT_UNITS:
        label, unit = RESULT_UNITS[name]
        return f"{label} [{unit}]"
    if name == "value" and value_unit:
        return f"objective [{value_unit}]"
    return name


def log_axis(vals):
    return len(vals) > 2 and vals[0] > 0 and vals[-1] / vals[0] > 20


def plot_sweep(path, out, x, y, z, title):
    import json
    from matplotlib.ticker import LogLocator, ScalarFormatter
    rows = [json.loads(l) for l in open(path) if l.strip()]
    xs = sorted({r["values"][x] for r in rows})
    fig, ax = plt.subplots(figsize=SIZE)
    ok = [r for r in rows if r.get("status") == "ok" and z in r.get("results", {})]
    bad = [r for r in rows if r.get("status") != "ok"]
    if y is None or len({r["values"].get(y) for r in rows}) <= 1:
        # one axis: a line
        pts = sorted((r["values"][x], r["results"][z]) for r in ok)
        ax.plot([p[0] for p in pts], [p[1] for p in pts], marker=".", color="tab:blue")
        for r in bad:
            ax.axvline(r["values"][x], color="red", lw=0.6, alpha=0.5)
        ax.set_ylabel(quantity(z))
        if bad:
            ax.plot([], [], color="red", lw=0.6, label="no solution or error")
            ax.legend(fontsize=8)
        ax.grid(True, alpha=0.3)
    else:
        ys = sorted({r["values"][y] for r in rows})
        grid = [[float("nan")] * len(xs) for _ in ys]
        for r in ok:
            grid[ys.index(r["values"][y])][xs.index(r["values"][x])] = r["results"][z]
        m = ax.pcolormesh(xs, ys, grid, shading="nearest", cmap="viridis")
        fig.colorbar(m, ax=ax, label=quantity(z))
        if bad:
            ax.scatter([r["values"][x] for r in bad], [r["values"][y] for r in bad], marker="x", color="red",
                       label="no solution or error")
            ax.legend(loc="upper right", fontsize=8)
        ax.set_ylabel(quantity(y))
        if log_axis(ys):
            ax.set_yscale("log")
    ax.set_xlabel(quantity(x))
    if log_axis(xs):
        ax.set_xscale("log")
        ax.xaxis.set_major_locator(LogLocator(base=10, subs=(1.0, 2.0, 5.0)))
        ax.xaxis.set_major_formatter(ScalarFormatter())
    # a long title is wrapped to the axes' width, never clipped at the figure's edges
    ax.set_title(textwrap.fill(title or f"{quantity(z)} over {quantity(x)}" + (f" and {quantity(y)}" if y else ""),
                               70), fontsize=10)
    fig.tight_layout()
    save(fig, out)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("kind", choices=["exchange", "relative", "compare", "sweep", "campaign", "keep"])
    ap.add_argument("args", nargs="+")
    ap.add_argument("--title", default=None)
    ap.add_argument("--x", help="sweep: JSON pointer on the horizontal axis")
    ap.add_argument("--y", help="sweep: JSON pointer on the vertical axis (none: a line over --x)")
    ap.add_argument("--z", help="sweep: result key shown in colour")
    a = ap.parse_args()
    if a.kind == "sweep":
        if len(a.args) != 2 or not (a.x and a.z):
            ap.error("sweep ROWS.jsonl OUT.png --x POINTER [--y POINTER] --z RESULT")
        plot_sweep(a.args[0], a.args[1], a.x, a.y, a.z, a.title)
    elif a.kind == "compare":
        if len(a.args) < 2:
            ap.error("compare OUT.png TRAJ.csv[=LABEL] ...")
        plot_compare(a.args[0], a.args[1:], a.title)
    else:
        if len(a.args) != 2:
            ap.error(f"{a.kind} TRAJ.csv OUT.png")
        {"exchange": plot_exchange, "relative": plot_relative, "campaign": plot_campaign, "keep": plot_keep}[a.kind](
            a.args[0], a.args[1], a.title)


if __name__ == "__main__":
    main()

#!/usr/bin/env python3
"""Figures from massx trajectory files (CSV from --trajectory), like the paper's.

  plot.py exchange TRAJ.csv OUT.png [--title T]  bodies during the exchange (Figs. 3, 5, 7-10)
  plot.py relative TRAJ.csv OUT.png [--title T]  relative trajectory afterwards (Figs. 4, 6)
  plot.py compare OUT.png TRAJ.csv[=LABEL] ...    relative orbits with projections (Fig. 11)
  plot.py sweep ROWS.jsonl OUT.png --x POINTER --y POINTER --z RESULT [--title T]
                                                  a result of a 2-D sweep as a colour map

Axes are labelled with the file's frame and units; throw and catch are marked.
Needs matplotlib (Debian: python3-matplotlib).
"""
import argparse
import csv
import re
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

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


def labels(ax, frame, three_d=True):
    ax.set_xlabel(f"x [m] ({frame} frame)")
    ax.set_ylabel(f"y [m] ({frame} frame)")
    if three_d:
        ax.set_zlabel(f"z [m] ({frame} frame)")


def at(rows, body, t):
    best = min((r for r in rows if r["body"] == body), key=lambda r: abs(r["t"] - t))
    return best["p"]


def plot_exchange(path, out, title):
    meta, rows = read(path)
    fig = plt.figure(figsize=SIZE)
    ax = fig.add_subplot(projection="3d")
    te, tm = meta["t_e"], meta["t_m"]
    ax.plot(*series(rows, "thrower", t_max=te), color=COLOURS["thrower"], ls="--", label="thrower before the throw")
    ax.plot(*series(rows, "thrower", t_min=te), color=COLOURS["thrower"], label="thrower after the throw")
    ax.plot(*series(rows, "payload"), color=COLOURS["payload"], lw=2, label="payload")
    ax.plot(*series(rows, "catcher", t_max=tm), color=COLOURS["catcher"], ls="--", label="catcher before the catch")
    ax.plot(*series(rows, "catcher", t_min=tm), color=COLOURS["catcher"], label="catcher after the catch")
    ax.scatter(*[[c] for c in at(rows, "payload", te)], color="black", marker="^", s=60, label=f"throw, t_e = {te:.1f} s")
    ax.scatter(*[[c] for c in at(rows, "payload", tm)], color="black", marker="o", s=60, label=f"catch, t_m = {tm:.1f} s")
    labels(ax, meta["frame"])
    ax.set_title(title or f"{meta.get('scenario', '')}: the exchange, and one period after the catch")
    ax.legend(loc="upper left", fontsize=8)
    save(fig, out)


def plot_relative(path, out, title):
    meta, rows = read(path)
    fig = plt.figure(figsize=SIZE)
    ax = fig.add_subplot(projection="3d")
    x, y, z = series(rows, "relative")
    ax.plot(x, y, z, color=COLOURS["relative"], lw=2, label="thrower relative to catcher, after the exchange")
    ax.scatter([x[0]], [y[0]], [z[0]], color="black", marker="o", s=60, label=f"catch, t_m = {meta['t_m']:.1f} s")
    ax.scatter([0], [0], [0], color=COLOURS["catcher"], marker="s", s=40, label="catcher")
    labels(ax, meta["frame"])
    ax.set_title(title or f"{meta.get('scenario', '')}: relative trajectory after the exchange (one period)")
    ax.legend(loc="upper left", fontsize=8)
    save(fig, out)


def plot_compare(out, specs, title):
    fig = plt.figure(figsize=SIZE)
    ax = fig.add_subplot(projection="3d")
    frame = "paper"
    cmap = ["tab:blue", "tab:orange", "tab:green", "tab:red", "tab:purple"]
    for i, spec in enumerate(specs):
        path, _, label = spec.partition("=")
        meta, rows = read(path)
        frame = meta["frame"]
        x, y, z = series(rows, "relative")
        c = cmap[i % len(cmap)]
        ax.plot(x, y, z, color=c, lw=2.5, label=label or meta.get("scenario", path))
        # projections on the coordinate planes through the axes' lower limits, drawn thin
        ax.plot(x, y, [min(z) - 0.2 * (max(z) - min(z) + 1)] * len(z), color=c, lw=0.7)
    lims = ax.get_xlim3d(), ax.get_ylim3d(), ax.get_zlim3d()
    for i, spec in enumerate(specs):
        path = spec.partition("=")[0]
        _, rows = read(path)
        x, y, z = series(rows, "relative")
        c = cmap[i % len(cmap)]
        ax.plot([lims[0][0]] * len(x), y, z, color=c, lw=0.7)
        ax.plot(x, [lims[1][1]] * len(y), z, color=c, lw=0.7)
    labels(ax, frame)
    ax.set_title(title or "relative trajectories after the exchange (thick), projections (thin)")
    ax.legend(loc="upper left", fontsize=8)
    save(fig, out)


def plot_sweep(path, out, x, y, z, title):
    import json
    rows = [json.loads(l) for l in open(path) if l.strip()]
    xs = sorted({r["values"][x] for r in rows})
    ys = sorted({r["values"][y] for r in rows})
    grid = [[float("nan")] * len(xs) for _ in ys]
    for r in rows:
        if r.get("status") == "ok" and z in r.get("results", {}):
            grid[ys.index(r["values"][y])][xs.index(r["values"][x])] = r["results"][z]
    fig, ax = plt.subplots(figsize=SIZE)
    m = ax.pcolormesh(xs, ys, grid, shading="nearest", cmap="viridis")
    fig.colorbar(m, ax=ax, label=z)
    bad = [(r["values"][x], r["values"][y]) for r in rows if r.get("status") != "ok"]
    if bad:
        ax.scatter([b[0] for b in bad], [b[1] for b in bad], marker="x", color="red", label="no solution or error")
        ax.legend(loc="upper right", fontsize=8)
    ax.set_xlabel(x)
    ax.set_ylabel(y)
    if len(xs) > 2 and xs[0] > 0 and xs[-1] / xs[0] > 20:
        ax.set_xscale("log")
    ax.set_title(title or f"{z} over {x} and {y}")
    save(fig, out)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("kind", choices=["exchange", "relative", "compare", "sweep"])
    ap.add_argument("args", nargs="+")
    ap.add_argument("--title", default=None)
    ap.add_argument("--x", help="sweep: JSON pointer on the horizontal axis")
    ap.add_argument("--y", help="sweep: JSON pointer on the vertical axis")
    ap.add_argument("--z", help="sweep: result key shown in colour")
    a = ap.parse_args()
    if a.kind == "sweep":
        if len(a.args) != 2 or not (a.x and a.y and a.z):
            ap.error("sweep ROWS.jsonl OUT.png --x POINTER --y POINTER --z RESULT")
        plot_sweep(a.args[0], a.args[1], a.x, a.y, a.z, a.title)
    elif a.kind == "compare":
        if len(a.args) < 2:
            ap.error("compare OUT.png TRAJ.csv[=LABEL] ...")
        plot_compare(a.args[0], a.args[1:], a.title)
    else:
        if len(a.args) != 2:
            ap.error(f"{a.kind} TRAJ.csv OUT.png")
        (plot_exchange if a.kind == "exchange" else plot_relative)(a.args[0], a.args[1], a.title)


if __name__ == "__main__":
    main()

#!/usr/bin/env python3
"""Renders every kind of figure of scripts/plot.py from a fresh massx trajectory and checks the
PNGs: the signature, the size the script promises (1200 x 900) and a non-trivial file size; and
the truth figure of scripts/truth_inclination.py (1320 x 504)."""
import os
import struct
import subprocess
import sys
import tempfile

massx, root = sys.argv[1], sys.argv[2]
py = "/usr/bin/python3" if os.path.exists("/usr/bin/python3") else sys.executable
plot = os.path.join(root, "scripts", "plot.py")
with tempfile.TemporaryDirectory() as d:
    traj = os.path.join(d, "t.csv")
    subprocess.run([massx, "optimize", "min-dv", os.path.join(root, "configs/paper-3.json"),
                    "--trajectory", traj], check=True, stdout=subprocess.DEVNULL)
    # the file itself: header, frame, and the payload at the catcher at t_m
    lines = open(traj).read().splitlines()
    assert lines[0].startswith("# massx trajectory") and "frame paper" in lines[0], lines[0]
    assert lines[2] == "t,body,x,y,z,vx,vy,vz", lines[2]
    t_m = float(lines[1].split("t_m = ")[1].split(" s")[0])
    rows = [l.split(",") for l in lines[3:]]
    at_tm = {r[1]: [float(v) for v in r[2:5]] for r in rows if float(r[0]) == t_m and r[1] in ("payload", "catcher")}
    gap = max(abs(a - b) for a, b in zip(at_tm["payload"], at_tm["catcher"]))
    assert gap < 1e-6, f"payload misses the catcher at t_m by {gap} m"
    assert {r[1] for r in rows} == {"thrower", "payload", "catcher", "relative"}
    camp = os.path.join(d, "campaign.csv")
    subprocess.run([massx, "campaign", os.path.join(root, "configs/campaign-reshape.json"), "--trajectory", camp],
                   check=True, stdout=subprocess.DEVNULL)
    keep = os.path.join(d, "keep.csv")
    subprocess.run([massx, "campaign", os.path.join(root, "configs/campaign-keep.json"), "--trajectory", keep],
                   check=True, stdout=subprocess.DEVNULL)
    cases = {"exchange": [traj], "relative": [traj], "compare": None, "campaign": None, "keep": None}
    for kind in cases:
        png = os.path.join(d, kind + ".png")
        args = ([py, plot, kind, png, traj + "=a", traj + "=b"] if kind == "compare" else
                [py, plot, kind, camp, png] if kind == "campaign" else
                [py, plot, kind, keep, png] if kind == "keep" else [py, plot, kind, traj, png])
        subprocess.run(args, check=True)
        data = open(png, "rb").read()
        assert data[:8] == b"\x89PNG\r\n\x1a\n", f"{kind}: not a PNG"
        w, h = struct.unpack(">II", data[16:24])
        assert (w, h) == (1200, 900), f"{kind}: {w} x {h}, expected 1200 x 900"
        assert len(data) > 20000, f"{kind}: only {len(data)} bytes"
        print(f"{kind}: {w} x {h}, {len(data)} bytes")
    # the truth figure: the paper's plans over the inclination, through `massx sweep`
    png = os.path.join(d, "inclination.png")
    subprocess.run([py, os.path.join(root, "scripts", "truth_inclination.py"), "--massx", massx, "--root", root,
                    "--out", png, "--step", "45"], check=True)
    data = open(png, "rb").read()
    assert data[:8] == b"\x89PNG\r\n\x1a\n", "inclination: not a PNG"
    w, h = struct.unpack(">II", data[16:24])
    assert (w, h) == (1320, 504), f"inclination: {w} x {h}, expected 1320 x 504"
    assert len(data) > 20000, f"inclination: only {len(data)} bytes"
    print(f"inclination: {w} x {h}, {len(data)} bytes")
    # sweeps: a colour map over two axes, a line over one, axes named by quantity and unit
    import json
    rows2 = os.path.join(d, "rows2.jsonl")
    with open(rows2, "w") as f:
        for i, (m, v) in enumerate([(mm, vv) for mm in (0.2, 1.0, 5.0) for vv in (-0.3, -0.2)]):
            f.write(json.dumps({"index": i, "values": {"/payload/mass": m, "/thrower/velocity/0": v},
                                "status": "ok" if i != 3 else "no_solution", "results": {"dv_norm": m - v}}) + "\n")
    for kind, extra in (("sweep2d", ["--y", "/thrower/velocity/0"]), ("sweep1d", [])):
        png = os.path.join(d, kind + ".png")
        subprocess.run([py, plot, "sweep", rows2, png, "--x", "/payload/mass", "--z", "dv_norm", *extra], check=True)
        data = open(png, "rb").read()
        w, h = struct.unpack(">II", data[16:24])
        assert data[:8] == b"\x89PNG\r\n\x1a\n" and (w, h) == (1200, 900), f"{kind}: {w} x {h}"
        print(f"{kind}: {w} x {h}, {len(data)} bytes")
print("7 passed, 0 failed")

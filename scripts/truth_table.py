#!/usr/bin/env python3
"""What the paper's plans become in a real orbit: the table of docs/truth.md.

Usage: truth_table.py --massx BIN --root DIR [--write | --check]
Runs `massx truth` on every plan of the paper (2.1 roots 1 and 2, 3.1, 3.2, 3.3) at the
inclinations 51.6 deg (ISS) and 97.5 deg (sun-synchronous), in two-body and in two-body + J2
gravity, and the J2 plan re-targeted (--retarget). Prints the markdown table; --write puts it
into docs/truth.md between the markers, --check exits 1 if docs/truth.md differs from it.
The scenarios are the paper's with orbit.inclination_deg added (the reference orbit's radius
follows from omega = 0.0011 1/s and Earth's mu: 6906 km, 528 km altitude)."""

import argparse
import json
import os
import subprocess
import sys
import tempfile

BEGIN, END = "<!-- truth-table: begin (scripts/truth_table.py --write) -->", "<!-- truth-table: end -->"


def fmt0(x, spec):
    """x formatted by spec, without a "-0" for a value that rounds to zero."""
    t = format(x, spec)
    return t[1:] if t.startswith("-") and not t.strip("-0.e+") else t


def below(x, tol):
    """A converged residual: "< tol" when |x| is below it (its digits there are rounding noise of
    the iterations, which a change elsewhere may move), else the value."""
    return f"< {tol:.0e}" if abs(x) < tol else f"{x:.1e}"


def run(massx, *args):
    p = subprocess.run([massx, *map(str, args)], capture_output=True, text=True, timeout=600)
    if p.returncode not in (0, 1):
        sys.exit(f"truth_table: massx {' '.join(map(str, args))} failed ({p.returncode}): {p.stderr}")
    return json.loads(p.stdout) if p.stdout.strip() else None, p


def table(massx, root):
    tmp = tempfile.mkdtemp(prefix="massx-truth-")
    rows = []
    plans = [("2.1 root 1", "paper-2.1.json", ["--plan", "drift-stop"]),
             ("2.1 root 2", "paper-2.1.json", None),
             ("3.1 closest", "paper-3.json", ["--plan", "closest"]),
             ("3.2 min-dv", "paper-3.json", ["--plan", "min-dv"]),
             ("3.3 min-time", "paper-3.3.json", ["--plan", "min-time"])]
    for inc in (51.6, 97.5):
        for label, cfg, how in plans:
            with open(os.path.join(root, "configs", cfg)) as f:
                sc = json.load(f)
            sc["orbit"]["inclination_deg"] = inc
            path = os.path.join(tmp, f"{cfg}-{inc}.json")
            with open(path, "w") as f:
                json.dump(sc, f)
            if how is None:  # the second drift-stop root, by its catch time
                ds, _ = run(massx, "solve-drift-stop", path, "--roots", 2, "--json")
                how = ["--te", repr(ds["solutions"][1]["t_e"]), "--tm", repr(ds["solutions"][1]["t_m"])]
            two, _ = run(massx, "truth", path, *how, "--gravity", "two-body", "--json")
            j2, _ = run(massx, "truth", path, *how, "--gravity", "j2", "--retarget", "--json")
            rt = j2["retarget"]
            # the same J2 flight had the mechanism caught anything within 1 km (a what-if: the
            # payload's momentum delivered to the catcher wherever the payload is at t_m)
            net = dict(sc, errors=dict(sc.get("errors", {}), capture_radius=1000.0))
            net_path = path + ".net.json"
            with open(net_path, "w") as f:
                json.dump(net, f)
            caught, _ = run(massx, "truth", net_path, *how, "--gravity", "j2", "--json")

            def drift(d):  # the drift of what really flies: after a miss, without the payload
                t = d["truth"]
                return f"{t['drift_per_rev']:.3f}" + ("" if t["captured"] else " (lost)")
            rows.append(f"| {label} | {inc} | {j2['plan']['t_m'] - j2['plan']['t_e']:.1f} | "
                        f"{j2['plan']['dv_norm']:.4f} | {fmt0(j2['cw']['drift_per_rev'], '.4f')} | "
                        f"{two['truth']['miss_norm']:.3f} | {drift(two)} | "
                        f"{j2['truth']['miss_norm']:.3f} | {drift(j2)} | {caught['truth']['drift_per_rev']:.3f} | "
                        f"{rt['status']} | {rt['t_m_change']:+.3f} | {rt['dv_change_norm']:.2e} | "
                        f"{below(rt['miss_norm'], 1e-5)} | {below(rt['drift_per_rev'], 1e-3)} |")
    head = ("| plan | i [deg] | flight [s] | \\|dv\\| [m/s] | CW drift [m/rev] | two-body miss [m] | "
            "two-body drift [m/rev] | J2 miss [m] | J2 drift [m/rev] | J2 drift if caught [m/rev] | "
            "retarget | Δt_m [s] | \\|Δdv\\| [m/s] | final miss [m] | final drift [m/rev] |\n|" + "---|" * 15)
    return head + "\n" + "\n".join(rows) + "\n"


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--massx", required=True)
    ap.add_argument("--root", required=True)
    g = ap.add_mutually_exclusive_group()
    g.add_argument("--write", action="store_true")
    g.add_argument("--check", action="store_true")
    a = ap.parse_args()
    t = table(a.massx, a.root)
    doc = os.path.join(a.root, "docs", "truth.md")
    if not (a.write or a.check):
        print(t, end="")
        return 0
    with open(doc) as f:
        text = f.read()
    i, j = text.index(BEGIN) + len(BEGIN), text.index(END)
    if a.write:
        with open(doc, "w") as f:
            f.write(text[:i] + "\n" + t + text[j:])
        return 0
    if text[i:j].strip() != t.strip():
        print("docs/truth.md is not what massx gives now; regenerate with --write. Now:\n" + t)
        return 1
    print("docs/truth.md matches massx truth")
    return 0


if __name__ == "__main__":
    sys.exit(main())

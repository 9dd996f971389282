#!/usr/bin/env python3
"""Runs every case of the paper through the massx CLI and compares with the printed values.

Reads tests/data/paper.json (per value: section, quantity, printed value, printed precision,
verdict, and for errata the corrected value and its reason), runs the massx commands it names,
prints one table (section, quantity, printed, massx, difference, verdict) and exits 1 if any
value has drifted from its recorded verdict:
  reproduced: |massx - printed| <= precision (half a unit of the last printed digit);
  erratum:    |massx - printed| >  precision and |massx - corrected| <= corrected_tolerance.
Standard library only.
"""
import argparse
import json
import math
import os
import subprocess
import sys


def pointer(doc, ptr):
    for part in [p for p in ptr.split("/") if p != ""]:
        doc = doc[int(part)] if isinstance(doc, list) else doc[part]
    return doc


def compute(name, out, root):
    if name in ("r2_max", "r2_min"):
        r2 = [sum(c * c for c in s["position"]) for s in out["states"]]
        return max(r2) if name == "r2_max" else min(r2)
    if name in ("eq13_sin", "eq13_cos"):
        # eq. (12): C1 (8 sin s - 6 s cos s) + K (x0 cos s - 2 z0 sin s) = 0, K = k(k+2)/(k+1)^2,
        # normalised as the paper prints it, with 13230 s cos s
        sc = json.load(open(os.path.join(root, "configs/paper-2.1.json")))
        k = sc["payload"]["mass"] / sc["thrower"]["mass"]
        x0, z0 = sc["thrower"]["position"][0], sc["thrower"]["position"][2]
        c1 = out["C"][0]
        big_k = k * (k + 2) / (k + 1) ** 2
        norm = 13230 / (6 * c1)
        return norm * (8 * c1 - 2 * big_k * z0) if name == "eq13_sin" else norm * big_k * x0
    raise KeyError(name)


def fmt(x):
    if isinstance(x, str):
        return x
    if x == 0:
        return "0"
    return f"{x:.6g}" if abs(x) >= 1e-3 else f"{x:.4e}"


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--massx", required=True, help="path of the massx binary")
    ap.add_argument("--data", default=None, help="expected values (default tests/data/paper.json)")
    ap.add_argument("--root", default=os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
    ap.add_argument("--perturb", default=None, metavar="QUANTITY=DELTA",
                    help="add DELTA to the massx value of QUANTITY (a self-test of the check)")
    args = ap.parse_args()
    root = os.path.abspath(args.root)
    data = json.load(open(args.data or os.path.join(root, "tests/data/paper.json")))
    outputs = {}
    for name, cmd in data["runs"].items():
        argv = [args.massx] + [os.path.join(root, c) if c.startswith("configs/") else c for c in cmd]
        p = subprocess.run(argv, capture_output=True, text=True)
        if p.returncode not in (0, 1) or not p.stdout.strip():
            print(f"run {name} failed (exit {p.returncode}): {' '.join(argv)}\n{p.stderr}", file=sys.stderr)
            return 2
        outputs[name] = json.loads(p.stdout)
    perturb = None
    if args.perturb:
        q, d = args.perturb.rsplit("=", 1)
        perturb = (q, float(d))

    rows, drift = [], 0
    for e in data["values"]:
        out = outputs[e["run"]]
        got = compute(e["compute"], out, root) if "compute" in e else pointer(out, e["pointer"])
        if not isinstance(got, str):
            got = got * e.get("scale", 1.0)
            if perturb and perturb[0] == e["quantity"]:
                got += perturb[1]
        printed = e["printed"]
        if isinstance(got, str):
            diff = "-"
            matches_printed = False
        else:
            diff = got - printed
            matches_printed = abs(diff) <= e["precision"] * (1 + 1e-12) + 1e-15
        if e["verdict"] == "reproduced":
            ok = matches_printed
            verdict = "reproduced" if ok else "DRIFT (recorded: reproduced)"
        else:
            c = e["corrected"]
            near = got == c if isinstance(c, str) else (not isinstance(got, str) and abs(got - c) <= e["corrected_tolerance"])
            ok = (not matches_printed) and near
            verdict = f"erratum {e['erratum']}" if ok else f"DRIFT (recorded: erratum, corrected {fmt(c)})"
        drift += 0 if ok else 1
        rows.append((e["section"], e["quantity"], fmt(printed), fmt(got),
                     diff if isinstance(diff, str) else fmt(diff), verdict))
    widths = [max(len(r[i]) for r in rows + [("section", "quantity", "printed", "massx", "difference", "verdict")]) for i in range(6)]
    head = ("section", "quantity", "printed", "massx", "difference", "verdict")
    line = lambda r: "  ".join(str(c).ljust(w) for c, w in zip(r, widths)).rstrip()
    print(line(head))
    print(line(tuple("-" * w for w in widths)))
    for r in rows:
        print(line(r))
    n_err = sum(1 for e in data["values"] if e["verdict"] == "erratum")
    print(f"\n{len(rows)} values: {len(rows) - n_err} reproduced, {n_err} errata (docs/errata.md), {drift} drifted")
    return 1 if drift else 0


if __name__ == "__main__":
    sys.exit(main())

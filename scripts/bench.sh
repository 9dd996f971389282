#!/usr/bin/env bash
# Benchmarks: library medians (Google Benchmark), massx end to end, and the baseline in the same
# run (the numpy/scipy reference solving the same three section-3 problems). Prints medians and
# the ratio. Usage: scripts/bench.sh [REPETITIONS] (default 9).
set -euo pipefail
cd "$(dirname "$0")/.."
reps=${1:-9}

scripts/setup.sh >/dev/null
cmake --preset release >/dev/null
cmake --build --preset release >/dev/null
py=python3
[ -x /usr/bin/python3 ] && py=/usr/bin/python3

echo "== library (Google Benchmark, $reps repetitions, medians)"
build/release/bin/bench_massx --benchmark_repetitions="$reps" --benchmark_report_aggregates_only=true \
  --benchmark_out=build/release/bench.json --benchmark_out_format=json | grep -E "median|Benchmark|---"

echo "== massx end to end (30 runs each, median wall time)"
"$py" - <<'PY'
import statistics, subprocess, time
cases = [("optimize closest", ["optimize", "closest", "configs/paper-3.json"]),
         ("optimize min-dv", ["optimize", "min-dv", "configs/paper-3.json"]),
         ("optimize min-time (>= 100 s)", ["optimize", "min-time", "configs/paper-3.3.json"])]
for name, args in cases:
    ts = []
    for _ in range(30):
        t0 = time.perf_counter()
        subprocess.run(["build/release/bin/massx"] + args + ["--json"], check=True, stdout=subprocess.DEVNULL)
        ts.append(time.perf_counter() - t0)
    print(f"{name:32s} median {1e3 * statistics.median(ts):7.2f} ms")
PY

echo "== sweep: optimize min-dv around configs/paper-3.json, --jobs 2 (median of 3)"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
for n in 25 50 100; do
  cat > "$tmp/grid-$n.json" <<JSON
{"base": "$PWD/configs/paper-3.json", "command": ["optimize", "min-dv"],
 "axes": [{"pointer": "/payload/mass", "logspace": [0.25, 4, $n]},
          {"pointer": "/thrower/velocity/0", "linspace": [-0.26, -0.20, $n]}]}
JSON
  "$py" - "$tmp/grid-$n.json" "$n" <<'PY'
import os, statistics, subprocess, sys, time
grid, n = sys.argv[1], int(sys.argv[2])
ts = []
for k in range(3):
    out = f"{grid}.{k}.jsonl"
    t0 = time.perf_counter()
    subprocess.run(["build/release/bin/massx", "sweep", grid, "--jobs", "2", "--out", out], check=True, stderr=subprocess.DEVNULL)
    ts.append(time.perf_counter() - t0)
    os.remove(out)
m = statistics.median(ts)
print(f"{n * n:6d} points: median {m:6.2f} s wall, {1e3 * m / (n * n):.3f} ms per point")
PY
done

echo "== baseline in the same run: numpy scan + scipy SLSQP of the three problems (tests/reference/paper_reference.py)"
base=$("$py" tests/reference/paper_reference.py | grep "BASELINE TIMING" | sed -E 's/.*median = ([0-9.]+) s.*/\1/')
echo "baseline median: $base s"
"$py" - "$base" <<'PY'
import json, sys
base = float(sys.argv[1])
d = json.load(open("build/release/bench.json"))
med = {b["run_name"]: b["real_time"] for b in d["benchmarks"] if b.get("aggregate_name") == "median"}
units = {b["run_name"]: b["time_unit"] for b in d["benchmarks"] if b.get("aggregate_name") == "median"}
scale = {"ns": 1e-9, "us": 1e-6, "ms": 1e-3, "s": 1.0}
three = sum(med[n] * scale[units[n]] for n in ("BM_optimize_closest", "BM_optimize_min_dv", "BM_optimize_min_time_100s"))
print(f"massx library, the three problems together: {three * 1e3:.3f} ms; baseline / massx = {base / three:.0f}x")
mc = [b for b in d["benchmarks"] if b.get("aggregate_name") == "median" and b["run_name"] == "BM_monte_carlo_1_thread"][0]
print(f"Monte Carlo: {mc['items_per_second'] / 1e6:.2f} million samples per second on one core")
PY

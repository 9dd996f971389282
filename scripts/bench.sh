#!/usr/bin/env bash
# Benchmarks: library medians (Google Benchmark), massx end to end, and the baselines in the same
# run (the numpy/scipy reference solving the same three section-3 problems, and the competent
# numpy/scipy optimizer of issue 16, bench/optimize_baseline.py). Prints medians and the ratios. Usage: scripts/bench.sh [REPETITIONS] [truth] (default 9 repetitions; with
# "truth", only the truth section: issue 12, one plan flown with its 10-revolution drift
# against the numpy/scipy solve_ivp baseline, and the re-targeting).
# BENCH_BUILD=DIR uses the binaries already built in DIR (DIR/bin/massx, DIR/bin/bench_massx)
# instead of configuring and building the release preset.
set -euo pipefail
cd "$(dirname "$0")/.."
reps=${1:-9}
only=${2:-all}
# the section alone, as `scripts/bench.sh python` or `scripts/bench.sh truth`
case $reps in truth|python) only=$reps; reps=${2:-9} ;; esac

scripts/setup.sh >/dev/null
bdir=${BENCH_BUILD:-build/release}
if [ -z "${BENCH_BUILD:-}" ]; then
  cmake --preset release >/dev/null
  cmake --build --preset release >/dev/null
fi
py=python3
[ -x /usr/bin/python3 ] && py=/usr/bin/python3

truth_section() {
  # The machine is shared: a core can run 2x slower for tens of seconds when the other one is
  # busy. So the library and the baseline are measured back to back in each of
  # $TRUTH_ROUNDS rounds (default 3), and the ratio is the median of the rounds' ratios.
  local rounds=${TRUTH_ROUNDS:-3} runs=$(( reps > 9 ? reps : 9 )) r out
  local log="$bdir/bench-truth-rounds.txt"
  : > "$log"
  echo "== truth: fly one plan with its 10-rev drift (issue 12; configs/paper-2.1-iss.json, first drift-stop root, two-body + J2, rtol 1e-12)"
  echo "   $rounds rounds of: library (Google Benchmark, $reps repetitions, median), then the baseline"
  echo "   (bench/truth_baseline.py: scipy solve_ivp DOP853 at the same tolerance, median of $runs runs)"
  for r in $(seq 1 "$rounds"); do
    echo "-- round $r: library"
    "$bdir"/bin/bench_massx --benchmark_filter='^BM_truth_' --benchmark_repetitions="$reps" \
      --benchmark_report_aggregates_only=true --benchmark_out="$bdir/bench-truth-$r.json" \
      --benchmark_out_format=json 2>/dev/null | grep -E "median"
    echo "-- round $r: baseline"
    # OPENBLAS_CORETYPE / OPENBLAS_L2_SIZE, where the machine sets them, slow a current numpy:
    # unset for the baseline only. The baseline checks its miss and drift against massx's.
    out=$(env -u OPENBLAS_CORETYPE -u OPENBLAS_L2_SIZE "$py" bench/truth_baseline.py \
      --scenario configs/paper-2.1-iss.json --massx "$bdir/bin/massx" --runs "$runs") \
      || { echo "$out"; echo "bench: the baseline disagrees with massx or failed" >&2; exit 1; }
    if [ "$r" = 1 ]; then echo "$out"; else echo "$out" | grep -E "AGREEMENT|BASELINE TIMING"; fi
    echo "$r $bdir/bench-truth-$r.json $(echo "$out" | grep "BASELINE TIMING" | sed -E 's/.*median = ([0-9.]+) s.*/\1/')" >> "$log"
  done
  "$py" - "$log" <<'PY'
import json, statistics, sys
scale = {"ns": 1e-9, "us": 1e-6, "ms": 1e-3, "s": 1.0}
rows, ext = [], []
for line in open(sys.argv[1]):
    r, path, base = line.split()
    d = json.load(open(path))
    med = {b["run_name"]: b["real_time"] * scale[b["time_unit"]] for b in d["benchmarks"]
           if b.get("aggregate_name") == "median"}
    rows.append((int(r), med["BM_truth_fly_plan_10_revs"], med["BM_truth_fly_plan_no_drift"],
                 med["BM_truth_retarget"], float(base)))
    ext.append((med["BM_truth_fly_plan_10_revs_extended"], med["BM_truth_fly_plan_10_revs"],
                med["BM_truth_fly_one_body_10_revs_extended"], med["BM_truth_fly_one_body_10_revs"]))
print("-- summary (medians; ms)")
print(f"{'round':>5} {'fly 10 revs':>12} {'fly, no drift':>14} {'retarget':>10} {'baseline':>10} {'ratio':>7}")
for r, fly, fly0, rt, base in rows:
    print(f"{r:5d} {fly * 1e3:12.3f} {fly0 * 1e3:14.3f} {rt * 1e3:10.3f} {base * 1e3:10.1f} {base / fly:6.0f}x")
fly = statistics.median(x[1] for x in rows)
fly0 = statistics.median(x[2] for x in rows)
rt = statistics.median(x[3] for x in rows)
base = statistics.median(x[4] for x in rows)
ratio = statistics.median(x[4] / x[1] for x in rows)
def verdict(ok): return "met" if ok else "NOT met"
print(f"library fly_plan, 10-rev drift:  {fly * 1e3:8.3f} ms   (target <= 1 ms: {verdict(fly <= 1e-3)})")
print(f"library fly_plan, no drift:      {fly0 * 1e3:8.3f} ms")
print(f"baseline (solve_ivp DOP853):     {base * 1e3:8.1f} ms")
print(f"baseline / library, median of the rounds' ratios: {ratio:.0f}x   (target >= 300x: {verdict(ratio >= 300)})")
print(f"library retarget (10 revs):      {rt * 1e3:8.3f} ms   (target <= 20 ms: {verdict(rt <= 20e-3)})")
# extended precision (TruthModel::extended, long double states): its cost over double
print(f"extended precision, fly_plan 10-rev drift: {statistics.median(x[0] for x in ext) * 1e3:8.3f} ms "
      f"({statistics.median(x[0] / x[1] for x in ext):.1f}x double); fly of one body 10 revs: "
      f"{statistics.median(x[2] for x in ext) * 1e3:.3f} ms ({statistics.median(x[2] / x[3] for x in ext):.1f}x double)")
PY
}

if [ "$only" = truth ]; then
  truth_section
  exit 0
fi

# Python (issue 15), only when asked: scripts/bench.sh [REPETITIONS] python. import massx: a
# call's overhead over the library, and throw_dv over 10^6 pairs against a NumPy baseline in
# the same run (bench/python_bench.py; docs/performance.md "Python").
if [ "$only" = python ]; then
  echo "== python: import massx (bench/python_bench.py, $reps rounds)"
  PYTHONPATH="$bdir/python" "$py" bench/python_bench.py --rounds "$reps" --massx "$bdir/bin/massx"
  exit 0
fi

echo "== library (Google Benchmark, $reps repetitions, medians)"
"$bdir"/bin/bench_massx --benchmark_filter='-^BM_truth_' --benchmark_repetitions="$reps" --benchmark_report_aggregates_only=true \
  --benchmark_out="$bdir/bench.json" --benchmark_out_format=json | grep -E "median|Benchmark|---"

echo "== massx end to end (30 runs each, median wall time)"
MASSX_BIN="$bdir/bin/massx" "$py" - <<'PY'
import os, statistics, subprocess, time
cases = [("optimize closest", ["optimize", "closest", "configs/paper-3.json"]),
         ("optimize min-dv", ["optimize", "min-dv", "configs/paper-3.json"]),
         ("optimize min-time (>= 100 s)", ["optimize", "min-time", "configs/paper-3.3.json"])]
for name, args in cases:
    ts = []
    for _ in range(30):
        t0 = time.perf_counter()
        subprocess.run([os.environ["MASSX_BIN"]] + args + ["--json"], check=True, stdout=subprocess.DEVNULL)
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
  MASSX_BIN="$bdir/bin/massx" "$py" - "$tmp/grid-$n.json" "$n" <<'PY'
import os, statistics, subprocess, sys, time
grid, n = sys.argv[1], int(sys.argv[2])
ts = []
for k in range(3):
    out = f"{grid}.{k}.jsonl"
    t0 = time.perf_counter()
    subprocess.run([os.environ["MASSX_BIN"], "sweep", grid, "--jobs", "2", "--out", out], check=True, stderr=subprocess.DEVNULL)
    ts.append(time.perf_counter() - t0)
    os.remove(out)
m = statistics.median(ts)
print(f"{n * n:6d} points: median {m:6.2f} s wall, {1e3 * m / (n * n):.3f} ms per point")
PY
done

echo "== baseline in the same run: numpy scan + scipy SLSQP of the three problems (tests/reference/paper_reference.py)"
base=$("$py" tests/reference/paper_reference.py | grep "BASELINE TIMING" | sed -E 's/.*median = ([0-9.]+) s.*/\1/')
echo "baseline median: $base s"
echo "== baseline in the same run: a competent numpy/scipy solver of the three problems (bench/optimize_baseline.py:"
echo "   closed-form STM, vectorised 2000 x 2000 scan of the drift-stop residual, Illinois refinement, scipy SLSQP polish)"
# it checks its optima against massx's and exits non-zero when they differ
out=$(env -u OPENBLAS_CORETYPE -u OPENBLAS_L2_SIZE "$py" bench/optimize_baseline.py --massx "$bdir/bin/massx" --runs 5) \
  || { echo "$out"; echo "bench: the optimize baseline disagrees with massx or failed" >&2; exit 1; }
echo "$out"
base16=$(echo "$out" | grep "BASELINE TIMING" | sed -E 's/.*median = ([0-9.]+) s.*/\1/')
"$py" - "$base16" "$bdir/bench.json" <<'PY'
import json, sys
base = float(sys.argv[1])
d = json.load(open(sys.argv[2]))
med = {b["run_name"]: b for b in d["benchmarks"] if b.get("aggregate_name") == "median"}
scale = {"ns": 1e-9, "us": 1e-6, "ms": 1e-3, "s": 1.0}
names = ("BM_optimize_closest", "BM_optimize_min_dv", "BM_optimize_min_time_100s")
t = {n: med[n]["real_time"] * scale[med[n]["time_unit"]] for n in names}
three = sum(t.values())
def verdict(ok): return "met" if ok else "NOT met"
for n in names:
    print(f"{n:28s} {t[n] * 1e3:7.3f} ms  (target <= 0.1 ms: {verdict(t[n] <= 1e-4)}), "
          f"{med[n].get('evaluations', float('nan')):.0f} evaluations per search "
          f"({med[n].get('throws', float('nan')):.0f} of them full throws)")
print(f"massx library, the three problems together: {three * 1e3:.3f} ms (target <= 0.3 ms: {verdict(three <= 3e-4)})")
print(f"optimize baseline / massx = {base / three:.0f}x   (target >= 3000x: {verdict(base / three >= 3000)})")
PY
"$py" - "$base" "$bdir/bench.json" <<'PY'
import json, sys
base = float(sys.argv[1])
d = json.load(open(sys.argv[2]))
med = {b["run_name"]: b["real_time"] for b in d["benchmarks"] if b.get("aggregate_name") == "median"}
units = {b["run_name"]: b["time_unit"] for b in d["benchmarks"] if b.get("aggregate_name") == "median"}
scale = {"ns": 1e-9, "us": 1e-6, "ms": 1e-3, "s": 1.0}
three = sum(med[n] * scale[units[n]] for n in ("BM_optimize_closest", "BM_optimize_min_dv", "BM_optimize_min_time_100s"))
print(f"massx library, the three problems together: {three * 1e3:.3f} ms; baseline / massx = {base / three:.0f}x")
mc = [b for b in d["benchmarks"] if b.get("aggregate_name") == "median" and b["run_name"] == "BM_monte_carlo_1_thread"][0]
print(f"Monte Carlo: {mc['items_per_second'] / 1e6:.2f} million samples per second on one core")
PY

truth_section

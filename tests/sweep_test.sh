#!/usr/bin/env bash
# massx sweep end to end: rows independent of --jobs, shards that concatenate to the whole,
# an interrupted run finished by --resume, bad points as error rows. Usage: sweep_test.sh MASSX
set -euo pipefail
massx=$1
here=$(cd "$(dirname "$0")" && pwd)
d=$(mktemp -d)
trap 'rm -rf "$d"' EXIT
fails=0
passes=0
check() { if "$@"; then echo "ok: ${label}"; passes=$((passes + 1)); else echo "FAIL: ${label}"; fails=$((fails + 1)); fi; }

g=$here/data/sweep/grid-20x20.json
"$massx" sweep "$g" --jobs 1 --out "$d/j1.jsonl" 2>/dev/null
"$massx" sweep "$g" --jobs 2 --out "$d/j2.jsonl" 2>/dev/null
label="400 rows"; check test "$(wc -l < "$d/j1.jsonl")" -eq 400
label="--jobs 1 and --jobs 2 give the same bytes"; check cmp -s "$d/j1.jsonl" "$d/j2.jsonl"
for i in 0 1 2; do "$massx" sweep "$g" --shard "$i/3" --jobs 2 --out "$d/s$i.jsonl" 2>/dev/null; done
cat "$d/s0.jsonl" "$d/s1.jsonl" "$d/s2.jsonl" > "$d/shards.jsonl"
label="3 shards concatenate to the whole sweep"; check cmp -s "$d/j1.jsonl" "$d/shards.jsonl"
label="an existing output is not overwritten"; check bash -c "! '$massx' sweep '$g' --out '$d/j1.jsonl' 2>/dev/null"

# interrupted by SIGKILL midway, then resumed
g40=$here/data/sweep/grid-40x40.json
"$massx" sweep "$g40" --jobs 2 --out "$d/full.jsonl" 2>/dev/null
# killed once some rows are out, however fast the points are (a fixed timeout let a faster
# optimize finish all 1600 rows before the kill)
"$massx" sweep "$g40" --jobs 1 --out "$d/part.jsonl" 2>/dev/null &
pid=$!
for _ in $(seq 2000); do
  [ "$(wc -l < "$d/part.jsonl" 2>/dev/null || echo 0)" -ge 20 ] && break
  sleep 0.005
done
kill -KILL "$pid" 2>/dev/null || true
wait "$pid" 2>/dev/null || true
n_part=$(wc -l < "$d/part.jsonl" || echo 0)
label="the kill came midway ($n_part of 1600 rows)"; check test "$n_part" -gt 0 -a "$n_part" -lt 1600
printf '{"index":99999,"values":{' >> "$d/part.jsonl" # as if killed in the middle of a row
"$massx" sweep "$g40" --jobs 2 --resume --out "$d/part.jsonl" 2>/dev/null
label="--resume completes it to the same file"; check cmp -s "$d/full.jsonl" "$d/part.jsonl"

# bad points: error rows, and the sweep finishes
"$massx" sweep "$here/data/sweep/grid-bad-points.json" --out "$d/bad.csv" 2>/dev/null
label="bad points give error rows (CSV)"; check test "$(grep -c ',error,' "$d/bad.csv")" -eq 2
label="a singular point gives a no-solution row"; check test "$(grep -c ',no_solution,' "$d/bad.csv")" -eq 1
label="good points still give results"; check test "$(grep -c ',ok,' "$d/bad.csv")" -eq 1
label="CSV header"; check test "$(head -1 "$d/bad.csv" | cut -d, -f1-4)" = "index,/payload/mass,/throw/t_m,status"

# a file-writing option in a grid's command: refused before any point runs (every point would
# write the same file)
for opt in "campaign --oem" "truth --oem" "exchange --trajectory"; do
  set -- $opt
  printf '{"base": "%s", "command": ["%s", "%s", "%s/x.out"], "axes": [{"pointer": "/payload/mass", "values": [1]}]}' \
    "$here/../configs/campaign-keep.json" "$1" "$2" "$d" > "$d/g-$1.json"
  label="$opt in a sweep: exit 2 naming it, no file written"
  check bash -c "! '$massx' sweep '$d/g-$1.json' --out '$d/o-$1.jsonl' 2> '$d/e-$1' && grep -q -- '$2' '$d/e-$1' && grep -q 'do not apply to a sweep' '$d/e-$1' && test ! -e '$d/x.out'"
done

echo "$passes passed, $fails failed"
test "$fails" -eq 0

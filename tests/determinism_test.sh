#!/usr/bin/env bash
# Every subcommand on every bundled scenario, run twice, gives byte-identical output; the Monte
# Carlo gives the same bytes under --threads 1 and --threads 2. Usage: determinism_test.sh MASSX CONFIGS
set -uo pipefail
massx=$1
configs=$2
d=$(mktemp -d)
trap 'rm -rf "$d"' EXIT
passes=0
fails=0
same() { # label, then a command; runs it twice and compares stdout
  local label=$1
  shift
  "$@" > "$d/a" 2>/dev/null
  local rc1=$?
  "$@" > "$d/b" 2>/dev/null
  local rc2=$?
  if [ "$rc1" = "$rc2" ] && cmp -s "$d/a" "$d/b"; then passes=$((passes + 1)); else
    echo "FAIL: $label: two runs differ (exit $rc1 and $rc2)"
    fails=$((fails + 1))
  fi
}
for cfg in "$configs"/paper-*.json; do
  n=$(basename "$cfg")
  same "propagate $n" "$massx" propagate "$cfg" --json
  same "exchange $n" "$massx" exchange "$cfg" --json
  same "solve-drift-stop $n" "$massx" solve-drift-stop "$cfg" --json
  for o in closest min-dv min-time; do same "optimize $o $n" "$massx" optimize "$o" "$cfg" --json; done
  same "error-budget $n" "$massx" error-budget "$cfg" --json --samples 20000 --threads 2
  "$massx" error-budget "$cfg" --json --samples 20000 --threads 1 > "$d/t1" 2>/dev/null
  "$massx" error-budget "$cfg" --json --samples 20000 --threads 2 > "$d/t2" 2>/dev/null
  if cmp -s "$d/t1" "$d/t2"; then passes=$((passes + 1)); else
    echo "FAIL: error-budget $n: --threads 1 and --threads 2 differ"
    fails=$((fails + 1))
  fi
done
same "campaign campaign-reshape.json" "$massx" campaign "$configs/campaign-reshape.json" --json
echo "$passes passed, $fails failed"
test "$fails" -eq 0

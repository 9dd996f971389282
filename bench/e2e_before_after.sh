#!/usr/bin/env bash
# End to end, two massx binaries alternately: the median wall time of N runs (default 9) of
# each command, two rounds, so that the shared machine's slow minutes fall on both.
# Usage: bench/e2e_before_after.sh OLD_MASSX NEW_MASSX   (from the repository root)
set -euo pipefail
old=$1 new=$2 N=${N:-9}
cmds=("truth configs/paper-2.1-iss.json --plan drift-stop --retarget --json"
      "optimize min-dv configs/paper-3.json --json"
      "sweep configs/sweep-mass-drift.json --jobs 2"
      "campaign configs/campaign-keep.json --json"
      "exchange configs/paper-3.json --json")
for c in "${cmds[@]}"; do
  for r in 1 2; do
    for side in before after; do
      b=$old; [ $side = after ] && b=$new
      ts=()
      for _ in $(seq "$N"); do
        s=$(date +%s.%N)
        # shellcheck disable=SC2086
        "$b" $c >/dev/null 2>&1 || true
        e=$(date +%s.%N)
        ts+=("$(awk -v a="$s" -v b="$e" 'BEGIN { printf "%.6f", b - a }')")
      done
      med=$(printf "%s\n" "${ts[@]}" | sort -g | sed -n "$(( (N + 1) / 2 ))p")
      echo "$c | $side | round $r | median $med s"
    done
  done
done

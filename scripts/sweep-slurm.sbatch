#!/bin/bash
# Slurm job array for a sharded massx sweep: array task I runs shard I of SHARDS,
#   massx sweep $GRID --shard I/$SHARDS --jobs $SLURM_CPUS_PER_TASK --resume --out $OUT.shard-I
# and the same script run with MERGE=1 (a second, dependent job) concatenates the shards in
# order into $OUT through a temporary file and a rename, then removes the shard files.
#
# Submit (N shards; paths absolute and visible on every node, e.g. on a shared file system):
#
#   N=8
#   export GRID=$PWD/tests/data/sweep/grid-40x40.json OUT=$PWD/out/sweep.jsonl SHARDS=$N
#   export MASSX=$PWD/build/release/bin/massx
#   jid=$(sbatch --parsable --array=0-$((N-1)) --export=ALL,GRID,SHARDS,OUT,MASSX \
#         scripts/sweep-slurm.sbatch)
#   sbatch --parsable --dependency=afterok:${jid%%;*} --export=ALL,GRID,SHARDS,OUT,MERGE=1 \
#         scripts/sweep-slurm.sbatch
#
# The merge job starts only when every array task has succeeded (afterok on the array's job id
# waits for all its tasks). If a task fails, the merge job can never start: with
# DependencyParameters=kill_invalid_depend in slurm.conf Slurm cancels it, else `scancel` it.
# Then resubmit the array (or only the failed tasks, e.g. --array=3,5): --resume makes each
# shard continue from the rows already in its OUT.shard-I, and submit the merge job again.
# The merge can also be run by hand, without Slurm, once every shard is done:
#
#   GRID=... SHARDS=$N OUT=... MERGE=1 bash scripts/sweep-slurm.sbatch
#
# Environment (passed with --export):
#   GRID    the grid file                       (required for the shards)
#   SHARDS  the number of shards, N             (required; the array must be 0-(N-1))
#   OUT     the merged output file              (required; shards go to OUT.shard-I)
#   MASSX   the massx binary                    (default: build/release/bin/massx under the
#           submit directory, else `massx` in PATH; sbatch runs a copy of this script from
#           slurmd's spool, so the script cannot find the repository from its own path)
#   MERGE   1: merge the shards instead of running one
# Each shard uses --cpus-per-task threads (default 1); the rows do not depend on the count.
#
#SBATCH --job-name=massx-sweep
#SBATCH --ntasks=1
#SBATCH --cpus-per-task=1
set -euo pipefail
export PATH=${PATH:-/usr/local/sbin:/usr/local/bin:/usr/sbin:/usr/bin:/sbin:/bin}

die() { echo "sweep-slurm.sbatch: $*" >&2; exit 2; }

[[ -n ${SHARDS:-} ]] || die "SHARDS is not set (sbatch --export=ALL,GRID=...,SHARDS=...,OUT=...)"
[[ $SHARDS =~ ^[1-9][0-9]*$ ]] || die "SHARDS must be a positive integer, got '$SHARDS'"
[[ -n ${OUT:-} ]] || die "OUT is not set (sbatch --export=ALL,GRID=...,SHARDS=...,OUT=...)"

if [[ ${MERGE:-0} == 1 ]]; then
    for ((i = 0; i < SHARDS; i++)); do
        [[ -f $OUT.shard-$i ]] || die "merge: shard file '$OUT.shard-$i' is missing"
    done
    tmp=$(mktemp "$OUT.tmp.XXXXXX")
    trap 'rm -f -- "$tmp"' EXIT
    # CSV shards each begin with the header line: keep the first shard's only.
    header=$(head -n 1 -- "$OUT.shard-0")
    for ((i = 0; i < SHARDS; i++)); do
        if ((i > 0)) && [[ $header == index,* ]] && [[ $(head -n 1 -- "$OUT.shard-$i") == "$header" ]]; then
            tail -n +2 -- "$OUT.shard-$i"
        else
            cat -- "$OUT.shard-$i"
        fi
    done >"$tmp"
    chmod --reference="$OUT.shard-0" -- "$tmp" 2>/dev/null || true
    mv -f -- "$tmp" "$OUT"
    trap - EXIT
    for ((i = 0; i < SHARDS; i++)); do rm -f -- "$OUT.shard-$i"; done
    echo "sweep-slurm.sbatch: $SHARDS shards merged into $OUT"
    exit 0
fi

[[ -n ${GRID:-} ]] || die "GRID is not set (sbatch --export=ALL,GRID=...,SHARDS=...,OUT=...)"
[[ -n ${SLURM_ARRAY_TASK_ID:-} ]] || die "not an array task: submit with sbatch --array=0-$((SHARDS - 1))"
task=$SLURM_ARRAY_TASK_ID
((task < SHARDS)) || die "array task $task is out of range for SHARDS=$SHARDS (use --array=0-$((SHARDS - 1)))"

massx=${MASSX:-}
if [[ -z $massx ]]; then
    if [[ -n ${SLURM_SUBMIT_DIR:-} && -x $SLURM_SUBMIT_DIR/build/release/bin/massx ]]; then
        massx=$SLURM_SUBMIT_DIR/build/release/bin/massx
    else
        massx=$(command -v massx) || die "MASSX is not set and massx is not in PATH"
    fi
fi
[[ -x $massx ]] || die "massx binary '$massx' not found or not executable"

echo "sweep-slurm.sbatch: shard $task/$SHARDS of $GRID on $(hostname -s) -> $OUT.shard-$task"
exec "$massx" sweep "$GRID" --shard "$task/$SHARDS" --jobs "${SLURM_CPUS_PER_TASK:-1}" \
    --resume --out "$OUT.shard-$task"

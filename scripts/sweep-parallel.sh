#!/usr/bin/env bash
# Runs a massx sweep as SHARDS shards with GNU parallel, then merges them into OUT.
#
#   scripts/sweep-parallel.sh GRID.json SHARDS OUT [GNU parallel options...]
#
# Each shard I (0 <= I < SHARDS) is one job:
#   massx sweep GRID --shard I/SHARDS --jobs 1 --resume --out OUT.shard-I
# so a rerun after an interruption or a failure continues where each shard stopped. When every
# shard has succeeded the shard files are concatenated in shard order into a temporary file
# beside OUT, which is then renamed to OUT (OUT is never half-written), and the shard files are
# removed. If any shard fails the script exits non-zero and keeps the shard files for a rerun.
#
# Options after OUT go to GNU parallel before the command, for example:
#   -j 4                      at most 4 shards at once (default: one per core of each host)
#   -S :                      run on the local host through parallel's ssh-less local login
#   --sshlogin host1,host2    spread the shards over other hosts over ssh
# Remote hosts must see the same paths (a shared file system): the massx binary, GRID, and the
# folder of OUT, where each shard writes OUT.shard-I.
#
# MASSX overrides the binary (default: build/release/bin/massx in this repository); it is
# resolved to an absolute path. GRID and OUT are made absolute too, so the jobs do not depend on
# the directory they start in.
set -euo pipefail

usage() {
    cat >&2 <<'EOF'
usage: scripts/sweep-parallel.sh GRID.json SHARDS OUT [GNU parallel options...]
  GRID.json  the sweep grid file
  SHARDS     number of shards, a positive integer
  OUT        the merged output file (shards are written to OUT.shard-I first)
  options    passed to GNU parallel, e.g. -j 2, -S :, --sshlogin host1,host2
environment: MASSX=path/to/massx (default: build/release/bin/massx in the repository)
EOF
    exit 2
}

[[ $# -ge 3 ]] || usage
case "${1:-}" in -h|--help) usage ;; esac
grid=$1 shards=$2 out=$3
shift 3
[[ $shards =~ ^[1-9][0-9]*$ ]] || { echo "sweep-parallel.sh: SHARDS must be a positive integer, got '$shards'" >&2; usage; }
[[ -f $grid && -r $grid ]] || { echo "sweep-parallel.sh: grid file '$grid' not found or not readable" >&2; usage; }
[[ -n $out && ${out: -1} != / ]] || { echo "sweep-parallel.sh: OUT must be a file name, got '$out'" >&2; usage; }

if ! command -v parallel >/dev/null 2>&1; then
    echo "sweep-parallel.sh: GNU parallel is not installed; install it with:" >&2
    echo "    apt-get install parallel        (Debian/Ubuntu, as root)" >&2
    exit 2
fi

root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
massx=${MASSX:-$root/build/release/bin/massx}
if [[ $massx != */* ]]; then
    massx=$(command -v "$massx") || { echo "sweep-parallel.sh: MASSX '${MASSX}' not found in PATH" >&2; exit 2; }
fi
massx=$(realpath -e -- "$massx" 2>/dev/null) || { echo "sweep-parallel.sh: massx binary '${MASSX:-$root/build/release/bin/massx}' not found (build it, or set MASSX)" >&2; exit 2; }
[[ -x $massx ]] || { echo "sweep-parallel.sh: '$massx' is not executable (build it, or set MASSX)" >&2; exit 2; }
grid=$(realpath -- "$grid")
outdir=$(dirname -- "$out")
[[ -d $outdir ]] || { echo "sweep-parallel.sh: output folder '$outdir' does not exist" >&2; exit 2; }
out=$(realpath -- "$outdir")/$(basename -- "$out")

# The command is quoted here once, so that it reads the same on the local host and, through
# ssh, on a remote one; {} is the shard index given by parallel.
cmd="$(printf '%q' "$massx") sweep $(printf '%q' "$grid") --shard {}/$shards --jobs 1 --resume --out $(printf '%q' "$out").shard-{}"

status=0
# --will-cite: no citation notice (it would wait for input on a terminal).
parallel --will-cite "$@" "$cmd" ::: $(seq 0 $((shards - 1))) </dev/null || status=$?
if [[ $status -ne 0 ]]; then
    echo "sweep-parallel.sh: GNU parallel exited $status (failed shards: $status, or an error if > 100);" \
         "shard files kept; rerun the same command to resume" >&2
    exit 1
fi

for ((i = 0; i < shards; i++)); do
    [[ -f $out.shard-$i ]] || { echo "sweep-parallel.sh: shard file '$out.shard-$i' is missing" >&2; exit 1; }
done

tmp=$(mktemp "$out.tmp.XXXXXX")
trap 'rm -f -- "$tmp"' EXIT
# CSV shards each begin with the header line: keep the first shard's only.
header=$(head -n 1 -- "$out.shard-0")
for ((i = 0; i < shards; i++)); do
    if ((i > 0)) && [[ $header == index,* ]] && [[ $(head -n 1 -- "$out.shard-$i") == "$header" ]]; then
        tail -n +2 -- "$out.shard-$i"
    else
        cat -- "$out.shard-$i"
    fi
done >"$tmp"
chmod --reference="$out.shard-0" -- "$tmp" 2>/dev/null || true
mv -f -- "$tmp" "$out"
trap - EXIT
for ((i = 0; i < shards; i++)); do rm -f -- "$out.shard-$i"; done
echo "sweep-parallel.sh: $shards shards merged into $out" >&2

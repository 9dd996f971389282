#!/usr/bin/env bash
# Runs every subcommand, in every output format, on every scenario in configs/ and on the
# bad-input corpus (tests/data/bad/manifest.txt) with two massx binaries, and compares standard
# output, standard error, the exit code and the files written (--trajectory, --oem) byte for
# byte. For a restructuring that must not change an answer.
# Usage: scripts/compare-outputs.sh OLD_MASSX NEW_MASSX [WORKDIR]
# Prints one line per difference and exits 1 when there is any. Set SOURCE_DATE_EPOCH so that
# the OEM files' creation dates agree.
set -uo pipefail
cd "$(dirname "$0")/.."
old=$(realpath "$1") new=$(realpath "$2")
work=${3:-$(mktemp -d)}
export SOURCE_DATE_EPOCH=${SOURCE_DATE_EPOCH:-1700000000}
mkdir -p "$work/old" "$work/new"

cases=()
for cfg in configs/*.json; do
  case $(basename "$cfg") in sweep-*) continue ;; esac
  for fmt in "" "--json" "--csv"; do
    cases+=("propagate $cfg $fmt")
    cases+=("exchange $cfg $fmt")
    cases+=("solve-drift-stop $cfg $fmt")
    for o in closest min-dv min-time; do cases+=("optimize $cfg $o $fmt"); done
  done
  for fmt in "" "--json"; do
    cases+=("error-budget $cfg --samples 2000 --threads 1 $fmt")
    cases+=("error-budget $cfg --plan min-dv --samples 2000 --threads 1 $fmt")
    cases+=("truth $cfg --plan drift-stop $fmt")
    cases+=("truth $cfg --plan drift-stop --retarget $fmt")
    cases+=("truth $cfg --plan min-dv --revs 3 $fmt")
    cases+=("campaign $cfg $fmt")
    cases+=("exchange $cfg --show-revs --safety-revs 2 $fmt")
    cases+=("solve-drift-stop $cfg --roots 2 --both-closed $fmt")
  done
  cases+=("exchange $cfg --trajectory @T.csv")
  cases+=("exchange $cfg --dv 0.1 -0.2 0.05 --json")
  cases+=("truth $cfg --plan drift-stop --retarget --trajectory @T.csv --oem @O.oem --json")
  cases+=("truth $cfg --dv 0.1 -0.2 0.05 --json")
  cases+=("propagate $cfg --body catcher --to 6000 --step 600 --json")
  cases+=("campaign $cfg --trajectory @T.csv --json")
  cases+=("solve-drift-stop $cfg --trajectory @T.csv")
  cases+=("optimize min-dv $cfg --trajectory @T.csv")
done
cases+=("sweep configs/sweep-mass-drift.json --jobs 1")
while IFS='|' read -r file cmd _code _re; do
  file=$(echo "$file" | xargs); cmd=$(echo "$cmd" | xargs)
  [ -z "$file" ] && continue
  case $file in \#*) continue ;; esac
  sub=${cmd%% *}; rest=""; [ "$sub" != "$cmd" ] && rest=${cmd#* }
  cases+=("$sub tests/data/bad/$file $rest")
done < tests/data/bad/manifest.txt
for bad in "exchange configs/paper-3.json --te nan" "exchange configs/paper-3.json --safety-revs 0" \
           "optimize configs/paper-3.json fastest" "error-budget configs/paper-3.json --samples 0" \
           "truth configs/paper-3.json --revs 0" "nosuch configs/paper-3.json" "exchang configs/paper-3.json" \
           "--help" "exchange --help" "sweep --help" "campaign --help" "truth --help" "--version"; do
  cases+=("$bad")
done

diffs=0 n=0
for c in "${cases[@]}"; do
  n=$((n + 1))
  for side in old new; do
    bin=$old; [ $side = new ] && bin=$new
    # both binaries run in the same directory, so that a path in a message is the same
    d="$work/run"; rm -rf "$d" "$work/$side/$n"; mkdir -p "$d"
    # shellcheck disable=SC2086
    args=$(echo $c | sed "s#@#$d/#g; s#configs/#$PWD/configs/#g; s#tests/data#$PWD/tests/data#g")
    # shellcheck disable=SC2086
    (cd "$d" && timeout 300 "$bin" $args >"$d/stdout" 2>"$d/stderr"; echo $? >"$d/rc")
    # the sweep's summary line ends with its running time
    sed -i -E 's/^(massx sweep: .* errors, )[0-9.e+-]+ s$/\1(time) s/' "$d/stderr"
    mv "$d" "$work/$side/$n"
  done
  if ! diff -r -q "$work/old/$n" "$work/new/$n" >/dev/null; then
    diffs=$((diffs + 1))
    echo "DIFF [$n] massx $c"
    diff -r -q "$work/old/$n" "$work/new/$n" | sed 's/^/    /'
  fi
done
echo "compare-outputs: $n cases, $diffs differ (outputs in $work)"
[ "$diffs" -eq 0 ]

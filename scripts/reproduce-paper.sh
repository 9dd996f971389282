#!/usr/bin/env bash
# Reproduces every number the paper prints, from first principles, through the massx CLI.
# Installs what is missing, builds the release preset, prints the table (section, quantity,
# printed value, massx value, difference, verdict) and writes the figures to out/paper/.
# Exits non-zero if any value has drifted from its recorded verdict (tests/data/paper.json).
set -euo pipefail
cd "$(dirname "$0")/.."

scripts/setup.sh
# the build's progress goes to standard error (a first build takes a few minutes)
echo "reproduce-paper: building the release preset (the first build takes about 3 minutes)" >&2
cmake --preset release >/dev/null
cmake --build --preset release >&2
massx=build/release/bin/massx

# Debian's interpreter has matplotlib; another python3 earlier on PATH may not.
py=python3
[ -x /usr/bin/python3 ] && py=/usr/bin/python3

status=0
"$py" scripts/paper_table.py --massx "$massx" || status=$?

out=out/paper
mkdir -p "$out"
root_tm() { # catch time of drift-stop root N (0-based) of a scenario
  "$massx" solve-drift-stop "$1" --roots 2 --json | "$py" -c "import json,sys; print(repr(json.load(sys.stdin)['solutions'][$2]['t_m']))"
}
"$massx" exchange configs/paper-2.1.json --te 0 --tm "$(root_tm configs/paper-2.1.json 0)" --trajectory "$out/paper-2.1-root1.csv" >/dev/null
"$massx" exchange configs/paper-2.1.json --te 0 --tm "$(root_tm configs/paper-2.1.json 1)" --trajectory "$out/paper-2.1-root2.csv" >/dev/null
"$massx" solve-drift-stop configs/paper-2.2.json --both-closed --roots 1 --trajectory "$out/paper-2.2.csv" >/dev/null
"$massx" optimize closest configs/paper-3.json --trajectory "$out/paper-3.1-closest.csv" >/dev/null
"$massx" optimize min-dv configs/paper-3.json --trajectory "$out/paper-3.2-min-dv.csv" >/dev/null
"$massx" optimize min-time configs/paper-3.3.json --trajectory "$out/paper-3.3-min-time.csv" >/dev/null

plot() { "$py" scripts/plot.py "$@"; }
plot exchange "$out/paper-2.1-root1.csv" "$out/fig03-2.1-root1-exchange.png" --title "2.1, first root (s = 4.4386): the exchange (Fig. 3)"
plot relative "$out/paper-2.1-root1.csv" "$out/fig04-2.1-root1-relative.png" --title "2.1, first root: relative trajectory afterwards (Fig. 4)"
plot exchange "$out/paper-2.1-root2.csv" "$out/fig05-2.1-root2-exchange.png" --title "2.1, second root (s = 7.6994): the exchange (Fig. 5)"
plot relative "$out/paper-2.1-root2.csv" "$out/fig06-2.1-root2-relative.png" --title "2.1, second root: relative trajectory afterwards (Fig. 6)"
plot exchange "$out/paper-2.2.csv" "$out/fig07-2.2-both-closed.png" --title "2.2, u = 3pi/2: both orbits closed (Fig. 7)"
plot exchange "$out/paper-3.1-closest.csv" "$out/fig08-3.1-closest.png" --title "3.1, closest shape (global minimum, see docs/errata.md e1) (Fig. 8)"
plot exchange "$out/paper-3.2-min-dv.csv" "$out/fig09-3.2-min-dv.png" --title "3.2, cheapest throw (Fig. 9)"
plot exchange "$out/paper-3.3-min-time.csv" "$out/fig10-3.3-min-time.png" --title "3.3, fastest transfer with flight time >= 100 s (Fig. 10)"
plot compare "$out/fig11-3-relative-orbits.png" "$out/paper-3.1-closest.csv=3.1 closest" \
  "$out/paper-3.2-min-dv.csv=3.2 min-dv" "$out/paper-3.3-min-time.csv=3.3 min-time" \
  --title "Relative trajectories after the three optimised exchanges (Fig. 11)"
"$massx" truth configs/paper-2.1-iss.json --plan drift-stop --trajectory "$out/paper-2.1-iss-truth.csv" >/dev/null || true
"$massx" truth configs/paper-2.1-iss.json --plan drift-stop --retarget \
  --trajectory "$out/paper-2.1-iss-truth-retargeted.csv" >/dev/null || true
plot compare "$out/fig12-2.1-truth-vs-cw.png" "$out/paper-2.1-root1.csv=CW (closed)" \
  "$out/paper-2.1-iss-truth.csv=truth, two-body + J2 at 51.6 deg (misses by 10 m: payload lost, drifts)" \
  "$out/paper-2.1-iss-truth-retargeted.csv=truth, retargeted (caught, closed)" \
  --title "2.1, first root: the relative orbit in CW and in truth (10 revolutions)"
"$py" scripts/truth_inclination.py --massx "$massx" --root . --out "$out/fig13-truth-miss-vs-inclination.png" >/dev/null
echo
echo "What these plans become in a real orbit (massx truth: two-body and two-body + J2, re-targeted;"
echo "docs/truth.md):"
"$py" scripts/truth_table.py --massx "$massx" --root .
echo "figures and trajectories in $out/"
exit "$status"

#!/usr/bin/env bash
# clang-tidy (checks in .clang-tidy) on lib/ and app/, then the size limits
# (scripts/check-sizes.py); every finding is an error.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh >/dev/null
cmake -S . -B build/lint -DCMAKE_BUILD_TYPE=Debug -DCMAKE_EXPORT_COMPILE_COMMANDS=ON \
  -DMASSX_BUILD_TESTS=OFF >/dev/null
runner=$(command -v run-clang-tidy-14 || command -v run-clang-tidy || true)
files=(lib/src/*.cpp lib/src/commands/*.cpp app/main.cpp)
rc=0
if [ -n "$runner" ]; then
  out=$("$runner" -quiet -p build/lint -j 2 "${files[@]/#/$PWD/}" 2>&1) || rc=$?
else
  out=$(clang-tidy -p build/lint --quiet "${files[@]}" 2>&1) || rc=$?
fi
printf '%s\n' "$out" | grep -vE "^clang-tidy|^[0-9]+ warnings? (and [0-9]+ errors? )?generated|Suppressed|Use -header-filter|^$" || true
[ "$rc" -eq 0 ] && echo "lint: clean (${#files[@]} files)" || echo "lint: findings (exit $rc)"
# size limits (issue 24): functions <= 150 lines, classes <= 300
python3 scripts/check-sizes.py || rc=1
exit "$rc"

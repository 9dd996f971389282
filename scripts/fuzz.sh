#!/usr/bin/env bash
# Fuzzes the scenario parser and the library's numeric entry points with libFuzzer (clang,
# ASan + UBSan) for SECONDS each (default 30), on top of the seed corpus in tests/fuzz/corpus/.
# A finding stops the run and leaves the input in build/fuzz/findings/. Usage: scripts/fuzz.sh [SECONDS]
set -euo pipefail
cd "$(dirname "$0")/.."
secs=${1:-30}
scripts/setup.sh >/dev/null
san="-fsanitize=address,undefined -fno-sanitize-recover=all"
cmake -S . -B build/fuzz -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_COMPILER=clang++ \
  -DCMAKE_CXX_FLAGS="-fsanitize=fuzzer-no-link $san" -DMASSX_BUILD_FUZZ=ON \
  -DMASSX_BUILD_TESTS=OFF >/dev/null
cmake --build build/fuzz -j2 --target fuzz_scenario fuzz_numeric >/dev/null
mkdir -p build/fuzz/findings build/fuzz/work/scenario build/fuzz/work/numeric
export ASAN_OPTIONS="halt_on_error=1:detect_leaks=1"
export UBSAN_OPTIONS="halt_on_error=1:print_stacktrace=1"
status=0
for h in scenario numeric; do
  echo "== fuzz_$h for $secs s"
  # new inputs go to build/fuzz/work/$h; the committed seed corpus is read, not written
  build/fuzz/bin/fuzz_$h -max_total_time="$secs" -timeout=1 -rss_limit_mb=2048 \
    -max_len=4096 -print_final_stats=1 -artifact_prefix=build/fuzz/findings/"$h"- \
    build/fuzz/work/$h tests/fuzz/corpus/$h > build/fuzz/$h.log 2>&1 || status=1
  grep -E "stat::number_of_executed_units|stat::new_units_added|ERROR|SUMMARY|Test unit written|Done" build/fuzz/$h.log || tail -5 build/fuzz/$h.log
  if ls build/fuzz/findings/"$h"-* >/dev/null 2>&1; then
    echo "FINDING in fuzz_$h: $(ls build/fuzz/findings/"$h"-*)"
    status=1
  fi
done
exit "$status"

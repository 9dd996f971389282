#!/usr/bin/env bash
# The test command: installs what is missing, builds the sanitizer (debug) preset and runs every
# test with CTest. Exits non-zero on any failure.
set -euo pipefail
cd "$(dirname "$0")/.."

scripts/setup.sh
cmake --preset debug
cmake --build --preset debug
export ASAN_OPTIONS="halt_on_error=1:detect_leaks=1:abort_on_error=1"
export UBSAN_OPTIONS="halt_on_error=1:print_stacktrace=1"
ctest --test-dir build/debug --output-on-failure -j 2 "$@"

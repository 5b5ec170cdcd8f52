#!/usr/bin/env bash
# The unit and CLI tests under the sanitizers, built with clang 14 in their own folders:
#   address  build-fuzz/: AddressSanitizer + UndefinedBehaviorSanitizer (LeakSanitizer included),
#            every report fatal; the same build has the libFuzzer harnesses (tools/fuzz.sh), whose
#            corpus checks run here too (fuzz-* tests).
#   thread   build-tsan/: ThreadSanitizer on the threaded tests (Catch2 tag [threads]) and the
#            CLI's two-thread runs.
# By default the tier of tools/test.sh: under ASan the tests labelled sanitize (the unit tests,
# the fuzz corpora and fixed-seed runs, the fast CLI topics) with the random-case loops at
# APX_TEST_SCALE=0.25 (the same tests, fewer cases); --all: every test, at full scale, and fuzz
# runs 4 times longer.
# Usage: tools/sanitize.sh [address|thread|all] [--all] (default all). Suppressions: tools/sanitizers/.
set -euo pipefail
cd "$(dirname "$0")/.."
which="${1:-all}"
full=0; [ "${2:-}" = --all ] && full=1
jobs=$(nproc)
SECONDS=0
source tools/sanitizers/common.sh

if [ "$which" = address ] || [ "$which" = all ]; then
  configure_address_build
  cmake --build build-fuzz -j"$jobs"
  echo "tools/sanitize.sh: address build done at $SECONDS s"
  if [ $full = 1 ]; then
    APX_FUZZ_RUNS=20000 ctest --test-dir build-fuzz --output-on-failure -j"$jobs" -E '^build-flags$'
  else
    APX_TEST_SCALE=0.25 ctest --test-dir build-fuzz --output-on-failure -j"$jobs" -L sanitize
  fi
fi
echo "tools/sanitize.sh: address part done at $SECONDS s"
if [ "$which" = thread ] || [ "$which" = all ]; then
  configure_thread_build
  cmake --build build-tsan -j"$jobs" --target apx_thread_tests apx
  echo "tools/sanitize.sh: thread build done at $SECONDS s"
  ctest --test-dir build-tsan --output-on-failure -j"$jobs" -R '^(unit-threads|cli-threads)$'
fi
echo "tools/sanitize.sh: done at $SECONDS s"

#!/usr/bin/env bash
# The unit and CLI tests under the sanitizers, built with clang 14 in their own folders:
#   address  build-fuzz/: AddressSanitizer + UndefinedBehaviorSanitizer (LeakSanitizer included),
#            every report fatal; the same build has the libFuzzer harnesses (tools/fuzz.sh), whose
#            corpus checks run here too (fuzz-* tests).
#   thread   build-tsan/: ThreadSanitizer on the threaded tests (Catch2 tag [threads]) and the
#            CLI's two-thread runs.
# Usage: tools/sanitize.sh [address|thread|all] (default all). Suppressions: tools/sanitizers/.
set -euo pipefail
cd "$(dirname "$0")/.."
which="${1:-all}"
jobs=$(nproc)
SECONDS=0
source tools/sanitizers/common.sh

if [ "$which" = address ] || [ "$which" = all ]; then
  # the CLI tests whose premise is the plain build's speed say how they differ (tests/cli_test.sh)
  export APX_TEST_SANITIZED=1
  configure_address_build
  cmake --build build-fuzz -j"$jobs"
  ctest --test-dir build-fuzz --output-on-failure -j"$jobs" -E '^build-flags$'
fi
echo "tools/sanitize.sh: address part done at $SECONDS s"
if [ "$which" = thread ] || [ "$which" = all ]; then
  cmake -S . -B build-tsan -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_BUILD_TYPE=RelWithDebInfo -DAPX_SANITIZE=thread \
    -DBUILD_TESTING=ON >/dev/null
  cmake --build build-tsan -j"$jobs" --target apx_thread_tests apx
  ctest --test-dir build-tsan --output-on-failure -j"$jobs" -R '^(unit-threads|cli-threads)$'
fi

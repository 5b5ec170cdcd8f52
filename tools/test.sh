#!/usr/bin/env bash
# The test suite, in tiers (ctest LABELS, tests/CMakeLists.txt; docs/architecture.md lists every
# test with its tier and measured time).
#   bash tools/test.sh        what CI and the README run (about 25 minutes from a fresh clone
#                             here): dependencies, the plain build and every test but the long
#                             ones (the unit tests at full scale, the CLI by topic, pytest, the
#                             README's fast blocks, MPI), then the sanitizer tier: ASan+UBSan over
#                             the unit tests (at APX_TEST_SCALE=0.25), the fuzz corpora and the
#                             fast CLI subset (label sanitize), TSan over the threaded tests.
#   bash tools/test.sh --all  everything (65 minutes from a fresh clone here): the long tests too
#                             (readme-check --all, whose reruns of figures/regen/ alone took
#                             about an hour when they were recorded), every test
#                             under ASan+UBSan at full scale (cli-resume and cli-auto included),
#                             fuzz runs 4 times longer (20,000 inputs each).
# Each part's time is printed as it ends, and all of them at the end.
# APX_SANITIZERS=0 leaves the sanitizer tier out (a quick local run).
set -euo pipefail
cd "$(dirname "$0")/.."
all=0
case "${1:-}" in
  --all) all=1 ;;
  "") ;;
  *) echo "usage: tools/test.sh [--all]" >&2; exit 2 ;;
esac
SECONDS=0
times=()
failed=()
# One part, timed. With --all a failing test part does not stop the run (the sanitizer half
# would otherwise wait for a second hour-long run): every part runs, and the script fails at
# the end, naming them. The default tier stops at the first failure.
part() {
  local name=$1 start=$SECONDS rc=0
  shift
  if [ $all = 1 ]; then "$@" || rc=$?; else "$@"; fi
  times+=("$name: $((SECONDS - start)) s$([ $rc = 0 ] || echo " (FAILED, exit $rc)")")
  echo "tools/test.sh: $name done in $((SECONDS - start)) s$([ $rc = 0 ] || echo ", FAILED")"
  [ $rc = 0 ] || failed+=("$name")
}
summary() { printf 'tools/test.sh: %s\n' "${times[@]}" "total: $SECONDS s"; }
trap summary EXIT
part deps bash tools/deps.sh
part build bash tools/build.sh
if [ $all = 1 ]; then
  part tests ctest --test-dir build --output-on-failure -j"$(nproc)"
else
  part tests ctest --test-dir build --output-on-failure -j"$(nproc)" -LE long
fi
# the .deb packages, installed with apt-get and removed (root: --all only)
[ $all = 1 ] && part deb bash tools/deb-check.sh build
if [ "${APX_SANITIZERS:-1}" = 1 ]; then
  if [ $all = 1 ]; then
    part sanitizers-address bash tools/sanitize.sh address --all
    part sanitizers-thread bash tools/sanitize.sh thread --all
  else
    part sanitizers bash tools/sanitize.sh all
  fi
fi
if [ ${#failed[@]} -gt 0 ]; then
  echo "tools/test.sh: FAILED: ${failed[*]}" >&2
  exit 1
fi

#!/usr/bin/env bash
# The whole test suite: install dependencies, build, run every test through ctest, then
# check the fast command blocks of the README and docs/ (tools/readme-check.sh).
set -euo pipefail
cd "$(dirname "$0")/.."
SECONDS=0
trap 'echo "tools/test.sh: $SECONDS s"' EXIT
bash tools/deps.sh
bash tools/build.sh
ctest --test-dir build --output-on-failure -j"$(nproc)"
# The Python package's tests (pytest, from Debian's python3-pytest); any non-zero exit fails the
# suite, pytest's 5 (no tests collected) included. PYTHONPATH too, should the .pth be unwritable.
py=python3; [ -x /usr/bin/python3 ] && py=/usr/bin/python3  # Debian's, with python3-pytest
PYTHONPATH="$PWD/python${PYTHONPATH:+:$PYTHONPATH}" $py -m pytest -q python/tests
# The README's and docs/'s fast command blocks, against what the binary prints.
bash tools/readme-check.sh --fast
# Then the unit and CLI tests under AddressSanitizer + UndefinedBehaviorSanitizer (with the fuzz
# harnesses' corpus and fixed-seed runs) and the threaded ones under ThreadSanitizer
# (docs/reliability.md): two more clang builds, about 35 minutes of CI's 90 here.
# APX_SANITIZERS=0 leaves them out (a quick local run).
if [ "${APX_SANITIZERS:-1}" = 1 ]; then
  bash tools/sanitize.sh all
fi

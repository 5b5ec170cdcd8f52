#!/usr/bin/env bash
# Checks the README's and docs/'s marked command blocks against what the binary prints
# (tools/readme_check.py says how blocks are marked). --fast (default): the fast subset (CI);
# --all: every block, reruns of stored outputs included; --list: the commands only.
set -euo pipefail
cd "$(dirname "$0")/.."
[ -x build/apx ] || { echo "readme-check: build/apx is missing; run bash tools/build.sh first" >&2; exit 2; }
exec python3 tools/readme_check.py "$@"

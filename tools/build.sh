#!/usr/bin/env bash
# Configures and builds apx (Release) into build/.
set -euo pipefail
cd "$(dirname "$0")/.."
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release -DBUILD_TESTING=ON
cmake --build build -j"$(nproc)"
# the Python package, installed by pip into build/venv (tools/install-python.sh)
bash tools/install-python.sh build/venv build

#!/usr/bin/env bash
# The apx Python package, installed the one way (pip install .) into a virtual environment that
# sees Debian's packages (NumPy, pytest, setuptools: offline, no package index):
#   bash tools/install-python.sh [VENV [BUILD]]   default VENV build/venv, BUILD build
# setup.py builds in the CMake folder BUILD (nothing compiles again after tools/build.sh).
# Then: VENV/bin/python -c "import apx", or `. VENV/bin/activate`.
set -euo pipefail
cd "$(dirname "$0")/.."
venv=$(realpath -m "${1:-build/venv}")
build=$(realpath -m "${2:-build}")
py=python3; [ -x /usr/bin/python3 ] && py=/usr/bin/python3  # Debian's, as CMakeLists.txt
[ -x "$venv/bin/python" ] || "$py" -m venv --system-site-packages "$venv"
APX_CMAKE_BUILD_DIR=$build "$venv/bin/python" -m pip install --quiet --no-build-isolation --no-index \
  --disable-pip-version-check --force-reinstall --no-deps .
echo "import apx: $venv/bin/python (apx $("$venv/bin/python" -c 'import apx; print(apx.__version__)'))"

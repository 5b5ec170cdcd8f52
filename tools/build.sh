#!/usr/bin/env bash
# Configures and builds apx (Release) into build/.
set -euo pipefail
cd "$(dirname "$0")/.."
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release -DBUILD_TESTING=ON
cmake --build build -j"$(nproc)"
# `import apx` from anywhere: a .pth file in the interpreter's site folder names python/ (the
# package, with the module the build put there). Without write access, set PYTHONPATH instead.
py=python3; [ -x /usr/bin/python3 ] && py=/usr/bin/python3  # Debian's, as CMakeLists.txt
site=$($py -c 'import site; print(site.getsitepackages()[0])')
if mkdir -p "$site" 2>/dev/null && echo "$PWD/python" > "$site/apx.pth" 2>/dev/null; then
  echo "import apx: $site/apx.pth -> $PWD/python"
else
  echo "import apx: cannot write to $site; use PYTHONPATH=$PWD/python"
fi

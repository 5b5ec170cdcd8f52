#!/usr/bin/env bash
# `pip wheel .` offline (Debian's setuptools, no build isolation): the wheel holds the package,
# the compiled module and the CLI, and carries the version of the file VERSION; the installed
# package (tools/install-python.sh, in VENV) reports the same version, and its `apx` entry point
# runs the CLI.
#   tests/wheel_test.sh VENV BUILD SOURCE
set -euo pipefail
venv=$(realpath "$1") build=$(realpath "$2") src=$(realpath "$3")
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
fail() { echo "wheel_test: FAILED: $*" >&2; exit 1; }
version=$(head -1 "$src/VERSION")
cd "$src"
APX_CMAKE_BUILD_DIR=$build "$venv/bin/python" -m pip wheel --quiet --no-build-isolation --no-index --no-deps \
  --disable-pip-version-check -w "$work" .
wheel=$(ls "$work"/apx-"$version"-*.whl) || fail "no apx-$version wheel"
"$venv/bin/python" - "$wheel" <<'PY' || fail "the wheel's contents"
import sys, zipfile
names = zipfile.ZipFile(sys.argv[1]).namelist()
for want in ("apx/__init__.py", "apx/_cli.py", "apx/bin/apx", "apx/testing.py"):
    assert want in names, f"{want} not in the wheel"
assert any(n.startswith("apx/_apx") and n.endswith(".so") for n in names), "no compiled module in the wheel"
PY
cd "$work"  # away from the sources: the installed package only
got=$("$venv/bin/python" -c 'import apx, importlib.metadata as m; print(apx.__version__, m.version("apx"), apx.__file__)')
read -r module metadata file <<<"$got"
[ "$module" = "$version" ] && [ "$metadata" = "$version" ] || fail "versions: module $module, metadata $metadata, VERSION $version"
case "$file" in "$venv"/*) ;; *) fail "apx imported from $file, not from $venv" ;; esac
[ "$("$venv/bin/apx" --version)" = "apx $version" ] || fail "the entry point's apx --version"
h=$("$venv/bin/apx" exact "$src/models/memory2.json" "$src/models/memory2-policy.json" --horizon 2 --no-gradient --json |
    "$venv/bin/python" -c 'import json, sys; print(json.load(sys.stdin)["entropy"]["lower"])')
[ -n "$h" ] || fail "the entry point's apx exact"
echo "wheel_test: ok (apx $version: wheel contents, module and metadata versions, entry point)"

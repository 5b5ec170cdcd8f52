#!/usr/bin/env bash
# The .deb packages (cpack -G DEB in build/), installed on this machine with apt-get as a user
# would, checked, and removed again. Needs root (sudo otherwise); `tools/test.sh --all` runs it.
#   bash tools/deb-check.sh [BUILD]   (default build/)
set -euo pipefail
cd "$(dirname "$0")/.."
src=$PWD build=$(realpath "${1:-build}")
SUDO=""; [ "$(id -u)" -ne 0 ] && SUDO=sudo
fail() { echo "deb-check: FAILED: $*" >&2; exit 1; }
version=$(head -1 VERSION)
dpkg-query -W apx >/dev/null 2>&1 && fail "a package apx is installed already: remove it first (apt-get remove apx apx-dev)"
out=$(mktemp -d)
work=$(mktemp -d)
cleanup() {
  $SUDO apt-get remove -y apx-dev apx >/dev/null 2>&1 || true
  rm -rf "$out" "$work"
}
trap cleanup EXIT
(cd "$build" && cpack -G DEB -B "$out" >/dev/null)
deb=$out/apx_${version}_amd64.deb dev=$out/apx-dev_${version}_amd64.deb
[ -f "$deb" ] && [ -f "$dev" ] || fail "cpack made $(ls "$out"/*.deb 2>/dev/null | xargs -n1 basename | tr '\n' ' ')"
depends=$(dpkg-deb -f "$deb" Depends)
for lib in libgmp10 libmpfr6 libmpfi0 libstdc++6; do
  grep -q "$lib" <<<"$depends" || fail "apx's Depends lacks $lib: $depends"
done
echo "deb-check: apx Depends: $depends"
DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y "$deb" "$dev" >/dev/null
[ "$(/usr/bin/apx --version)" = "apx $version" ] || fail "/usr/bin/apx --version"
man -w apx-exact >/dev/null || fail "man apx-exact is not found"
/usr/bin/apx exact models/memory2.json models/memory2-policy.json --horizon 2 --no-gradient >/dev/null || fail "apx exact"
# apx-dev: the consumer project finds the package with no prefix given
cmake -S tests/install/consumer -B "$work/consumer" -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build "$work/consumer" >/dev/null
"$work/consumer/consumer" models/memory2.json models/memory2-policy.json 2 | grep -q "^$version " || fail "the consumer against /usr"
$SUDO apt-get remove -y apx-dev apx >/dev/null
[ ! -e /usr/bin/apx ] || fail "/usr/bin/apx is left after apt-get remove"
echo "deb-check: ok (apx_${version} and apx-dev_${version} installed, apx --version, man, find_package from /usr, removed)"

#!/usr/bin/env bash
# `cmake --install` into a fresh prefix, then what a user of the installed tree does: the CLI
# and its version, a CMake project that finds the package (find_package(apx CONFIG), apx::apx)
# and computes H through libapx, the man pages (rendered by man without warnings) and the bash
# completion (sourced, asked for a command and an option).
#   tests/install_test.sh BUILD SOURCE
set -euo pipefail
build=$(realpath "$1") src=$(realpath "$2")
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
fail() { echo "install_test: FAILED: $*" >&2; exit 1; }
prefix=$work/prefix
cmake --install "$build" --prefix "$prefix" >/dev/null
version=$(head -1 "$src/VERSION")
[ "$("$prefix/bin/apx" --version)" = "apx $version" ] || fail "installed apx --version is not apx $version"
libdir=$(find "$prefix" -name "libapx.so.$version" -printf '%h\n')
[ -n "$libdir" ] || fail "no libapx.so.$version under $prefix"
for f in include/apx/engine/engine.hpp include/apx/version.hpp share/man/man1/apx.1 share/man/man1/apx-exact.1 \
         share/bash-completion/completions/apx; do
  [ -f "$prefix/$f" ] || fail "$f is not installed"
done
[ -f "$libdir/cmake/apx/apxConfig.cmake" ] && [ -f "$libdir/cmake/apx/apxConfigVersion.cmake" ] || fail "no apxConfig.cmake"
grep -q "$build\|$src" "$libdir/cmake/apx/"*.cmake && fail "the installed CMake files name the build or source folder"

# a consumer project, configured against the prefix only
cmake -S "$src/tests/install/consumer" -B "$work/consumer" -DCMAKE_PREFIX_PATH="$prefix" -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build "$work/consumer" >/dev/null
got=$("$work/consumer/consumer" "$src/models/memory2.json" "$src/models/memory2-policy.json" 3)
want=$("$prefix/bin/apx" exact "$src/models/memory2.json" "$src/models/memory2-policy.json" --horizon 3 --no-gradient --json |
       python3 -c "import json, sys; d = json.load(sys.stdin); print(d['arithmetic'], d['entropy']['lower'], d['entropy']['upper'])")
[ "$got" = "$version $want" ] || fail "the consumer printed '$got', apx exact '$version $want'"
# a version the package does not offer is refused by find_package
cp -r "$src/tests/install/consumer" "$work/consumer99"
sed -i "s/find_package(apx CONFIG REQUIRED)/find_package(apx 99 CONFIG REQUIRED)/" "$work/consumer99/CMakeLists.txt"
if cmake -S "$work/consumer99" -B "$work/consumer99/b" -DCMAKE_PREFIX_PATH="$prefix" >/dev/null 2>&1; then
  fail "find_package(apx 99) was accepted"
fi

# man pages: one per command (the commands apx --help lists), each rendered without warnings
commands=$("$prefix/bin/apx" --help | sed -n '/^Subcommands:/,$p' | awk 'NR > 1 && NF { print $1 }')
[ -n "$commands" ] || fail "no commands in apx --help"
for c in "" $commands; do
  page=$prefix/share/man/man1/apx${c:+-$c}.1
  [ -f "$page" ] || fail "no man page for '${c:-apx}'"
  warnings=$(MANWIDTH=100 man --warnings -l "$page" 2>&1 >/dev/null) || fail "man -l $page failed"
  [ -z "$warnings" ] || fail "man -l $page: $warnings"
done
# every option of apx exact --help is in its page
rendered=$(MANWIDTH=200 man -l "$prefix/share/man/man1/apx-exact.1" 2>/dev/null)
for opt in $("$prefix/bin/apx" exact --help | grep -oE -- '--[a-z][a-z-]*' | sort -u); do
  grep -q -- "$opt" <<<"$rendered" || fail "apx-exact.1 lacks $opt"
done

# bash completion: a command from its prefix, an option of that command, an import format
complete_words() {
  bash -c 'source "$1"; shift; COMP_WORDS=("$@"); COMP_CWORD=$(($# - 1)); _apx; echo "${COMPREPLY[*]}"' _ \
    "$prefix/share/bash-completion/completions/apx" "$@"
}
[ "$(complete_words apx exa)" = "exact" ] || fail "completion of 'apx exa': '$(complete_words apx exa)'"
[ "$(complete_words apx exact --hor)" = "--horizon" ] || fail "completion of 'apx exact --hor'"
[ "$(complete_words apx import p)" = "pomdp" ] || fail "completion of 'apx import p'"
[ "$(complete_words apx import pomdp --rat)" = "--rationalize" ] || fail "completion of 'apx import pomdp --rat'"
echo "install_test: ok (prefix layout, apx $version, find_package consumer, $(echo $commands | wc -w) man pages, completion)"

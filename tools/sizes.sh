#!/usr/bin/env bash
# The sizes docs/architecture.md holds the code to: no source file over 600 lines and no
# function over 80 lines, over src/, include/, proofs/ and python/ (C++ and Python). Functions
# are measured by Universal Ctags (its "end" field: the line a function's body closes on); a
# lambda counts in the function that holds it and on its own (ctags's __anon names). Prints every file and function over its limit
# and exits 1 if there is one.
# Usage: tools/sizes.sh [--all]   (--all: the 20 longest functions too, over or not)
set -euo pipefail
cd "$(dirname "$0")/.."
max_file=600 max_function=80
files=$(git ls-files src include proofs python | grep -E '\.(cpp|hpp|h|py)$')
status=0
while read -r n f; do
  [ "$f" = total ] && continue
  if [ "$n" -gt $max_file ]; then echo "file over $max_file lines: $f ($n)"; status=1; fi
done < <(echo "$files" | xargs wc -l)
functions=$(echo "$files" | xargs ctags --fields=+ne --kinds-c++=f --kinds-python=fm -o - 2>/dev/null |
  awk -F'\t' '{l = e = 0; for (i = 4; i <= NF; i++) { if ($i ~ /^line:/) l = substr($i, 6); if ($i ~ /^end:/) e = substr($i, 5) }
              if (e > 0) print e - l + 1, $2 ":" l, $1}' | sort -rn)
over=$(echo "$functions" | awk -v m=$max_function '$1 > m')
if [ -n "$over" ]; then
  echo "$over" | sed "s/^/function over $max_function lines: /"
  status=1
fi
[ "${1:-}" = --all ] && echo "$functions" | head -20
[ $status = 0 ] && echo "sizes: every file within $max_file lines, every function within $max_function"
exit $status

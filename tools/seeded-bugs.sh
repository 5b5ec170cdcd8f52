#!/usr/bin/env bash
# Seeds each of three bugs into a copy of the tree, builds it (plain Release, in build-seeded/)
# and runs the plain build's part of the default tier (ctest -LE long): the tier must catch
# every one. Prints, per bug, the tests that failed. The tree itself is never changed.
#   memory-key   merged mode's merge key ignores the memory state: its hash and its comparison
#                (src/engine/enumeration/merged.hpp)
#   rounding     bounds mode's upper pass rounds down when the passes run side by side
#                (src/engine/bounds/passes.hpp, run_two_passes)
#   hessian      the sign of the softmax's cross term in the score identity's Hessian
#                (src/engine/score_identity.hpp)
# Usage: tools/seeded-bugs.sh [BUG...]   (default: all three; about 8 minutes each here)
set -euo pipefail
cd "$(dirname "$0")/.."
bugs=("$@"); [ ${#bugs[@]} -gt 0 ] || bugs=(memory-key rounding hessian)
base=$(mktemp -d)
trap 'rm -rf "$base"' EXIT
chmod 755 "$base"  # cli-writes runs apx as another user (root ignores permissions)
work=$base/main  # with the shared folder beside it, as the tests expect
mkdir -p "$work"
git ls-files -z | xargs -0 cp --parents -t "$work"
ln -s "$(realpath ../shared)" "$base/shared"
seed() {  # FILE, the line as it is, the line with the bug
  python3 - "$work/$1" "$2" "$3" <<'PY'
import sys
path, good, bad = sys.argv[1:]
text = open(path).read()
if text.count(good) != 1:
    sys.exit(f"{path}: the line to seed is not there once: {good}")
open(path, "w").write(text.replace(good, bad))
PY
}
status=0
for bug in "${bugs[@]}"; do
  case "$bug" in  # the file, then each line as it is and with the bug
    memory-key) file=src/engine/enumeration/merged.hpp
                edits=('if (e.q != q || e.alpha.size() != alpha.size()) continue;' 'if (e.alpha.size() != alpha.size()) continue;'
                       'hash = std::hash<int>()(q) * hash::kGolden;' 'hash = hash::kGolden;') ;;
    rounding) file=src/engine/bounds/passes.hpp
              edits=('const RoundingScope up(Dir::Up);' 'const RoundingScope up(side_by_side ? Dir::Down : Dir::Up);') ;;
    hessian) file=src/engine/score_identity.hpp edits=('if (q == q2) v -= pi[i]' 'if (q == q2) v += pi[i]') ;;
    *) echo "unknown bug $bug" >&2; exit 2 ;;
  esac
  cp "$work/$file" "$base/original"
  for ((k = 0; k < ${#edits[@]}; k += 2)); do seed "$file" "${edits[k]}" "${edits[k + 1]}"; done
  (cd "$work" && cmake -S . -B build -DCMAKE_BUILD_TYPE=Release -DBUILD_TESTING=ON >/dev/null &&
     cmake --build build -j"$(nproc)" >/dev/null)
  set +e
  (cd "$work" && ctest --test-dir build -j"$(nproc)" -LE long >"$base/ctest-$bug.log" 2>&1)
  rc=$?
  set -e
  failed=$(grep -E '^\s+[0-9]+ - ' "$base/ctest-$bug.log" | sed -E 's/^\s+[0-9]+ - //' | tr '\n' ' ')
  if [ $rc -eq 0 ]; then
    echo "$bug: NOT caught"; status=1
  else
    echo "$bug: caught by $failed"
  fi
  cp "$base/original" "$work/$file"
done
exit $status

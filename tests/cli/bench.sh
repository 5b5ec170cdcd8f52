#!/usr/bin/env bash
# CLI tests: bench --derivatives against the brute-force peer. Usage: bench.sh APX SOURCE_DIR (ctest: cli-bench).
source "$(dirname "$0")/common.sh"

# apx bench --derivatives: the brute-force peer's values are checked against apx's enclosures.
if /usr/bin/python3 -c 'import mpmath' 2>/dev/null || python3 -c 'import mpmath' 2>/dev/null; then
  (cd "$src" && "$apx" bench --derivatives --horizon-max 2 --jets-max 2 --peer-max 2) >"$tmp/out" 2>&1
  check "bench --derivatives: the mpmath peer agrees with apx's enclosures at T=2" "[ $? -eq 0 ] && grep -q 'agrees' $tmp/out"
  # a peer whose entropy is off by 1e-20 (far above apx's 1e-25 enclosure): found out, exit 1
  cat >"$tmp/bad_peer.py" <<PYPEER
import json, subprocess, sys
from fractions import Fraction
out = json.loads(subprocess.run([sys.executable, "$src/tools/peer_mpmath.py"] + sys.argv[1:], capture_output=True, text=True, check=True).stdout)
out["entropy"] = str(Fraction(out["entropy"]) + Fraction(1, 10**20))
print(json.dumps(out))
PYPEER
  (cd "$src" && "$apx" bench --derivatives --horizon-max 2 --jets-max 0 --peer-max 2 --peer "$tmp/bad_peer.py") >"$tmp/out" 2>&1
  check "bench --derivatives: a peer off by 1e-20 in H is reported as disagreeing (exit 1)" "[ $? -eq 1 ] && grep -q 'DISAGREES' $tmp/out"
fi
finish

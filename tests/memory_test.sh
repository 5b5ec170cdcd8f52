#!/usr/bin/env bash
# The memory guards under a process limit (ulimit -v): a run that would exceed it is refused,
# or stops cleanly with exit 3 and a message; never an abort (134), a kill (137) or a crash.
# Not under the sanitizers (their shadow memory is far above any such limit).
# Usage: memory_test.sh APX SOURCE_DIR
set -u
apx=$1; m=$2/models; fail=0
check() { if ! eval "$2"; then echo "FAIL: $1"; fail=1; else echo "ok: $1"; fi; }
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
limited() { local kib=$1; shift; (ulimit -v "$kib"; exec "$apx" "$@") >"$tmp/out" 2>"$tmp/err"; }
g=$m/gridworld.json; gp=$m/gridworld-apx-trained.json

# merged mode past the limit: the live guard (its budget 60% of the limit) or the allocation
# that fails first (the address space also holds code, stacks and the allocator's slack)
limited 600000 exact "$g" "$gp" --horizon 8 --mode merged --max-work 1e9 --arithmetic interval --threads 2
rc=$?
check "merged at T=8 under 600 MB: exit 3 (rc $rc), the budget or 'out of memory'" \
  "[ $rc -eq 3 ] && grep -q -E 'over the memory budget of 35[0-9] MiB|out of memory \(585 MiB' $tmp/err"
# a batch's children are held before they merge: large beliefs (hallway's 120 states, 110
# children a class, exact rationals) must stay inside the budget, not run into the limit
if "$apx" import pomdp "$2/../shared/data/pomdp/hallway.POMDP" --rationalize 1e-6 -o "$tmp/hallway.json" >/dev/null 2>&1; then
  python3 -c "import json; m = json.load(open('$tmp/hallway.json')); A = m['actions']; json.dump({'format': 'apx-policy/1', 'memory': 0, 'parameterization': 'probabilities', 'rows': [{'history': [], 'values': {a: '1/%d' % len(A) for a in A}}]}, open('$tmp/hallway-uniform.json', 'w'))"
  limited 3000000 exact "$tmp/hallway.json" "$tmp/hallway-uniform.json" --horizon 5 --mode merged --no-gradient --max-memory 0.5
  rc=$?
  check "merged on hallway at T=5, budget 512 MiB, under 3 GB: refused by the budget (rc $rc), not by the limit" \
    "[ $rc -eq 3 ] && grep -q 'over the memory budget of 512 MiB' $tmp/err"
else
  echo "FAIL: hallway.POMDP does not import (../shared/data/pomdp/)"; fail=1
fi
# allocations past the guards' estimates (both passes of bounds mode, one on a worker thread)
limited 800000 exact "$g" "$gp" --horizon 10 --mode bounds --threads 2
rc=$?
check "bounds mode at T=10 under 800 MB: exit 3 (rc $rc) with a message, no abort" \
  "[ $rc -eq 3 ] && grep -q -E 'apx: refused: ' $tmp/err"
limited 400000 sample "$g" "$gp" --horizon 10 -M 8000000 --threads 2
rc=$?
check "sample of 8e6 trajectories under 400 MB: exit 3 (rc $rc) 'out of memory'" \
  "[ $rc -eq 3 ] && grep -q 'out of memory' $tmp/err"
limited 600000 optimize "$g" --horizon 10 --arithmetic interval --max-beliefs 1e9 --threads 2
rc=$?
check "optimize --arithmetic interval at T=10 under 600 MB: exit 3 (rc $rc) with a message" \
  "[ $rc -eq 3 ] && grep -q -E 'apx: refused: ' $tmp/err"
exit $fail

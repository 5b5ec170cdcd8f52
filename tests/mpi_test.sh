#!/usr/bin/env bash
# Bounds mode and the directed optimum over MPI ranks (mpirun -np 2 and 3, oversubscribed on a
# small machine) against one process, bit for bit: H's enclosure, its gradient and Hessian, the
# beliefs per step, the optimum, its table and its K = T policy (with --memory 1 beside it), on random models and the grid world at small T, with
# one and two threads; and what a run over ranks refuses.
# Usage: mpi_test.sh APX_BINARY SOURCE_DIR
set -euo pipefail
apx=$1
src=$2
tmp=$(mktemp -d)
trap '[ -n "${KEEP_TMP:-}" ] || rm -rf "$tmp"' EXIT
py=python3
[ -x /usr/bin/python3 ] && py=/usr/bin/python3
# Open MPI refuses root unless told; shared memory without ptrace's single copy (containers)
if [ "$(id -u)" = 0 ]; then export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1; fi
export OMPI_MCA_btl_vader_single_copy_mechanism=none OMPI_MCA_rmaps_base_oversubscribe=1
mpi() { local np=$1; shift; mpirun --oversubscribe -np "$np" "$@"; }
fail() { echo "FAIL: $*" >&2; exit 1; }

# Random models (rational probabilities with zeros) and memory-1 policies for them.
"$py" - "$tmp" <<'EOF'
import json, random, sys
from fractions import Fraction
out = sys.argv[1]
def dist(rng, keys, zeros=True):
    w = [rng.randint(0 if zeros else 1, 5) for _ in keys]
    if sum(w) == 0: w[0] = 1
    s = sum(w)
    return {k: str(Fraction(x, s)) for k, x in zip(keys, w) if x}
for seed in range(4):
    rng = random.Random(seed)
    n, na, no = rng.randint(2, 4), rng.randint(2, 3), rng.randint(2, 3)
    S = [f"s{i}" for i in range(n)]; A = [f"a{i}" for i in range(na)]; O = [f"o{i}" for i in range(no)]
    m = {"format": "apx-model/1", "name": f"random {seed}", "states": S, "observations": O, "actions": A,
         "initial": dist(rng, S, zeros=False),
         "transition": {s: dist(rng, S) for s in S},
         "emission": {s: {a: dist(rng, O) for a in A} for s in S}}
    json.dump(m, open(f"{out}/random{seed}.json", "w"))
    rows = [{"history": h, "values": dist(rng, A, zeros=False)} for h in [[]] + [[o] for o in O]]
    json.dump({"format": "apx-policy/1", "memory": 1, "parameterization": "probabilities", "rows": rows},
              open(f"{out}/random{seed}-policy.json", "w"))
EOF

# The JSON results of two runs, equal but for their seconds (nlohmann's doubles round-trip, so
# equal parsed numbers are equal bits).
same_json() {
  "$py" - "$1" "$2" <<'EOF' || fail "$3: $1 and $2 differ"
import json, sys
def strip(x):
    if isinstance(x, dict): return {k: strip(v) for k, v in x.items() if k not in ("seconds", "ranks")}
    if isinstance(x, list): return [strip(v) for v in x]
    return x
a, b = (strip(json.load(open(p))) for p in sys.argv[1:3])
sys.exit(0 if a == b else 1)
EOF
}

runs=0
for seed in 0 1 2 3; do
  model=$tmp/random$seed.json
  for T in 3 5; do
    derivatives=(); [ "$T" = 3 ] && derivatives=(--hessian)  # the gradient always, the Hessian at T = 3
    memory=(); [ "$T" = 3 ] && memory=(--memory 1)            # and the best memory-1 policy beside the optimum
    "$apx" optimize "$model" --horizon "$T" --arithmetic interval "${memory[@]}" --json --table "$tmp/one.table" \
      --policy-out "$tmp/one.policy" >"$tmp/one.json" 2>/dev/null
    "$apx" exact "$model" "$tmp/random$seed-policy.json" --horizon "$T" --mode bounds "${derivatives[@]}" --json \
      >"$tmp/one-h.json" 2>/dev/null
    for np in 2 3; do
      for threads in 1 2; do
        mpi "$np" "$apx" optimize "$model" --horizon "$T" --arithmetic interval "${memory[@]}" --threads "$threads" --json \
          --table "$tmp/many.table" --policy-out "$tmp/many.policy" >"$tmp/many.json" 2>"$tmp/err" ||
          { cat "$tmp/err" >&2; fail "optimize over $np ranks"; }
        same_json "$tmp/one.json" "$tmp/many.json" "random $seed optimize T=$T, $np ranks, $threads threads"
        cmp -s "$tmp/one.table" "$tmp/many.table" || fail "random $seed T=$T: the table over $np ranks differs"
        cmp -s "$tmp/one.policy" "$tmp/many.policy" || fail "random $seed T=$T: the policy over $np ranks differs"
        mpi "$np" "$apx" exact "$model" "$tmp/random$seed-policy.json" --horizon "$T" --mode bounds "${derivatives[@]}" \
          --threads "$threads" --json >"$tmp/many-h.json" 2>"$tmp/err" || { cat "$tmp/err" >&2; fail "exact over $np ranks"; }
        same_json "$tmp/one-h.json" "$tmp/many-h.json" "random $seed exact T=$T, $np ranks, $threads threads"
        runs=$((runs + 2))
      done
    done
  done
done

# The grid world (models/gridworld.json) at small T: the optimum in uncertified doubles with its
# table (T = 8: its last step fetches its vectors in several rounds),
# and H with its gradient under the trained policy.
grid=$src/models/gridworld.json
"$apx" optimize "$grid" --horizon 8 --arithmetic double --json --table "$tmp/one.table" >"$tmp/one.json" 2>/dev/null
mpi 3 "$apx" optimize "$grid" --horizon 8 --arithmetic double --json --table "$tmp/many.table" >"$tmp/many.json" 2>/dev/null ||
  fail "grid world optimize over 3 ranks"
same_json "$tmp/one.json" "$tmp/many.json" "grid world optimize T=8"
cmp -s "$tmp/one.table" "$tmp/many.table" || fail "grid world: the table over 3 ranks differs"
"$apx" exact "$grid" "$src/models/gridworld-apx-trained.json" --horizon 8 --mode bounds --json \
  >"$tmp/one-h.json" 2>/dev/null
mpi 2 "$apx" exact "$grid" "$src/models/gridworld-apx-trained.json" --horizon 8 --mode bounds --json \
  >"$tmp/many-h.json" 2>/dev/null || fail "grid world exact over 2 ranks"
same_json "$tmp/one-h.json" "$tmp/many-h.json" "grid world exact T=8"
runs=$((runs + 2))

# The run over ranks says what it sent: bytes per built step (steps 1 .. T-1), some of them
# nonzero, and each rank's peak memory.
"$py" - "$tmp/many-h.json" <<'EOF' || fail "the exchanged bytes per step"
import json, sys
r = json.load(open(sys.argv[1]))["ranks"]
assert r["count"] == 2, r
assert len(r["exchanged_bytes_per_step"]) == 7 and sum(r["exchanged_bytes_per_step"]) > 0, r
assert len(r["peak_memory_bytes"]) == 2 and all(b > 0 for b in r["peak_memory_bytes"]), r
EOF

# Refusals over ranks: a clear message and a non-zero exit, never a hang.
expect_refusal() {
  local what=$1 pattern=$2
  shift 2
  if timeout 60 "$@" >"$tmp/out" 2>"$tmp/err"; then fail "$what: accepted"; fi
  grep -q -- "$pattern" "$tmp/err" || { cat "$tmp/err" >&2; fail "$what: no message naming $pattern"; }
}
expect_refusal "tree mode over ranks" "add --mode bounds" mpirun --oversubscribe -np 2 "$apx" exact "$tmp/random0.json" \
  "$tmp/random0-policy.json" --horizon 3 --mode tree
expect_refusal "exact optimum over ranks" "add --arithmetic interval" mpirun --oversubscribe -np 2 "$apx" optimize "$tmp/random0.json" --horizon 3
expect_refusal "checkpoint over ranks" "checkpoint" mpirun --oversubscribe -np 2 "$apx" optimize "$tmp/random0.json" --horizon 3 \
  --arithmetic interval --checkpoint "$tmp/ck"
# bounds at the infinite horizon over ranks: one process's, bit for bit (exact sums over the ranks)
"$apx" exact "$src/models/memory2.json" "$src/models/memory2-policy.json" --horizon inf --gap 1e-5 --json --progress never \
  >"$tmp/inf1.json" 2>/dev/null || fail "the infinite horizon in one process"
for np in 2 3; do
  mpi $np "$apx" exact "$src/models/memory2.json" "$src/models/memory2-policy.json" --horizon inf --gap 1e-5 --mode bounds --json \
    --progress never >"$tmp/inf$np.json" 2>"$tmp/err" || fail "the infinite horizon over $np ranks"
  "$py" - "$tmp/inf1.json" "$tmp/inf$np.json" <<'EOF' || fail "the infinite horizon over ranks differs from one process"
import json, sys
a, b = (json.load(open(f)) for f in sys.argv[1:])
assert a["entropy"] == b["entropy"] and a["horizon_bounds"]["levels"] == b["horizon_bounds"]["levels"], (a["entropy"], b["entropy"])
EOF
done
# past the per-rank budget at a finite horizon: bounds that hold the tight value
"$apx" exact "$src/models/memory2.json" "$src/models/memory2-policy.json" --horizon 9 --mode bounds --no-gradient --json \
  --progress never >"$tmp/h9.json" 2>/dev/null
mpi 2 "$apx" exact "$src/models/memory2.json" "$src/models/memory2-policy.json" --horizon 9 --mode bounds --no-gradient --max-work 30 \
  --json --progress never >"$tmp/h9c.json" 2>"$tmp/err" || fail "bounds past the per-rank budget: refused"
grep -q "bounding H from the levels that fit" "$tmp/err" || fail "bounds past the per-rank budget: no note"
"$py" - "$tmp/h9.json" "$tmp/h9c.json" <<'EOF' || fail "bounds past the per-rank budget do not hold the tight value"
import json, sys
t, c = (json.load(open(f))["entropy"] for f in sys.argv[1:])
assert float(c["lower"]) <= float(t["lower"]) and float(t["upper"]) <= float(c["upper"]), (t, c)
EOF
# past the per-rank budget the optimum is bounded from the horizon that fits, as in one process
mpi 2 "$apx" optimize "$grid" --horizon 6 --arithmetic interval --max-beliefs 50 --json --table "$tmp/t2.json" >"$tmp/b2.json" \
  2>"$tmp/err" || fail "the optimum past the per-rank budget: refused"
grep -q "per rank" "$tmp/err" && grep -q "bounding the optimum from horizon" "$tmp/err" || fail "the optimum past the budget: no note"
"$apx" optimize "$grid" --horizon 6 --arithmetic interval --max-beliefs 50 --json --table "$tmp/t1.json" >"$tmp/b1.json" 2>/dev/null
"$py" - "$tmp/b1.json" "$tmp/b2.json" <<'EOF' || fail "the optimum bounded past the budget over ranks differs from one process"
import json, sys
a, b = (json.load(open(f)) for f in sys.argv[1:])
assert a["bounded_from"] == b["bounded_from"] == 4 and a["optimum"] == b["optimum"], (a["optimum"], b["optimum"])
EOF
echo "mpi: $runs runs over ranks equal to one process, bit for bit; refusals named"

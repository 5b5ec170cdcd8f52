#!/usr/bin/env bash
# Compares the outputs of two apx binaries (a refactoring must change nothing): exact --json in
# every mode and arithmetic on the embedded models and the grid world (bounds mode at horizons
# 0 and 1 too, and with the Hessian), optimize --json (its table and its policy), beliefs
# --expected (bounds mode's posteriors), the grid world's model and its variants, verify --json
# and sample; over MPI ranks (where the binaries have MPI and mpirun is there) bounds mode and
# the optimum, exchanged bytes included; and the old binary's level checkpoint resumed by the
# new one. Timings ("seconds", "estimated_seconds", "wall", rates, the ranks' peak memory) are
# left out.
# Usage: tools/compare-builds.sh OLD_APX NEW_APX [SHARED]   (exit 1 on any difference)
set -uo pipefail
cd "$(dirname "$0")/.."
old=$(realpath "$1"); new=$(realpath "$2"); shared=${3:-../shared}
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
strip() {  # drop timing fields and lines
  sed -E 's/"(estimated_)?seconds": [0-9.e+-]+/"\1seconds": T/; /wall|seq\/s|classes\/s|ms\/iteration/d; s/[0-9]+\.[0-9]+ s\b/T s/g'
}
cases=()
for pair in prop1:prop1-policy binary-symmetric:binary-symmetric-policy erasure:erasure-policy \
            two-sensors:two-sensors-policy reset-erasure:reset-erasure-policy memory2:memory2-policy memory2:memory2-logits; do
  model=models/${pair%%:*}.json; policy=models/${pair##*:}.json
  for mode in tree merged; do
    for ar in auto interval double; do
      cases+=("exact $model $policy -T 4 --json --hessian --mode $mode --arithmetic $ar")
    done
  done
  cases+=("exact $model $policy -T 6 --json --mode bounds" "exact $model $policy -T 6 --json --mode bounds --arithmetic double")
  cases+=("optimize ${model} -T 4 --json --table $tmp/t.json" "optimize ${model} -T 6 --json --arithmetic interval --table $tmp/t.json")
done
fin=$shared/data/published-final-policy.json
cases+=("exact models/gridworld.json $fin -T 5 --json"
        "exact models/gridworld.json $fin -T 6 --json --mode merged --arithmetic double"
        "exact models/gridworld.json $fin -T 8 --json --mode bounds"
        "optimize models/gridworld.json -T 7 --json --arithmetic interval --table $tmp/t.json"
        "sample models/memory2.json models/memory2-logits.json -T 3 --samples 20000 --seed 5"
        "exact models/memory2.json models/memory2-logits.json -T 0 --json --mode bounds"
        "exact models/memory2.json models/memory2-logits.json -T 1 --json --mode bounds --threads 1"
        "optimize models/memory2.json -T 1 --json --arithmetic interval --table $tmp/t.json"
        "beliefs models/memory2.json models/memory2-logits.json -T 6 --expected --csv $tmp/b.csv"
        "beliefs models/gridworld.json $fin -T 7 --expected --csv $tmp/b.csv"
        "gridworld" "gridworld --softmax-q last-sweep" "gridworld --robot-lag" "gridworld --uniform-start"
        "exact models/memory2.json models/memory2-logits.json -T 6 --json --mode bounds --hessian"
        "exact models/gridworld.json $fin -T 6 --json --mode bounds --hessian"
        "optimize models/gridworld.json -T 5 --json --arithmetic interval --table $tmp/t.json --policy-out $tmp/p.json"
        "verify --json")
# over ranks: the JSON without timings or peak memory
mpi_cases=()
if command -v mpirun >/dev/null && ldd "$old" | grep -q libmpi && ldd "$new" | grep -q libmpi; then
  mpi_cases=("2 exact models/gridworld.json $fin -T 8 --json --mode bounds"
             "3 exact models/memory2.json models/memory2-logits.json -T 6 --json --mode bounds --hessian"
             "2 optimize models/gridworld.json -T 6 --json --arithmetic interval --table $tmp/t.json --policy-out $tmp/p.json"
             "3 optimize models/gridworld.json -T 7 --json --arithmetic interval --table $tmp/t.json")
  if [ "$(id -u)" = 0 ]; then export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1; fi
  export OMPI_MCA_btl_vader_single_copy_mechanism=none OMPI_MCA_rmaps_base_oversubscribe=1
else
  echo "skipped: the MPI cases (no mpirun, or a binary without MPI)"
fi
json_strip() {
  python3 -c '
import json, sys
def strip(x):
    if isinstance(x, dict): return {k: strip(v) for k, v in x.items() if k not in ("seconds", "estimated_seconds", "peak_memory_bytes")}
    if isinstance(x, list): return [strip(v) for v in x]
    return x
print(json.dumps(strip(json.load(sys.stdin)), indent=1, sort_keys=True))'
}
diff=0
for c in "${cases[@]}"; do
  # shellcheck disable=SC2086
  "$old" $c 2>&1 | strip >"$tmp/old"
  [ -f "$tmp/b.csv" ] && mv "$tmp/b.csv" "$tmp/b-old.csv"
  # shellcheck disable=SC2086
  "$new" $c 2>&1 | strip >"$tmp/new"
  [ -f "$tmp/b.csv" ] && cat "$tmp/b-old.csv" >>"$tmp/old" && cat "$tmp/b.csv" >>"$tmp/new" && rm -f "$tmp/b.csv" "$tmp/b-old.csv"
  if cmp -s "$tmp/old" "$tmp/new"; then echo "same   $c"; else echo "DIFFER $c"; diff -u "$tmp/old" "$tmp/new" | head -20; diff=1; fi
done
for c in "${mpi_cases[@]}"; do
  np=${c%% *}; c=${c#* }
  for which in old new; do
    bin=$old; [ $which = new ] && bin=$new
    rm -f "$tmp/t.json" "$tmp/p.json"
    # shellcheck disable=SC2086
    mpirun --oversubscribe -np "$np" "$bin" $c 2>/dev/null | json_strip >"$tmp/$which"
    for f in t p; do [ -f "$tmp/$f.json" ] && cat "$tmp/$f.json" >>"$tmp/$which"; done
  done
  if cmp -s "$tmp/old" "$tmp/new"; then echo "same   mpirun -np $np $c"; else echo "DIFFER mpirun -np $np $c"; diff -u "$tmp/old" "$tmp/new" | head -20; diff=1; fi
done
# the old binary's level checkpoints (both passes), resumed by the new one: the same result
ck="exact models/gridworld.json $fin -T 8 --json --mode bounds --checkpoint $tmp/levels"
# shellcheck disable=SC2086
"$old" $ck 2>/dev/null | strip >"$tmp/old"
# shellcheck disable=SC2086
"$new" $ck --resume 2>/dev/null | strip >"$tmp/new"
if cmp -s "$tmp/old" "$tmp/new"; then echo "same   $ck, resumed by the new binary"; else echo "DIFFER $ck, resumed by the new binary"; diff -u "$tmp/old" "$tmp/new" | head -20; diff=1; fi
exit $diff

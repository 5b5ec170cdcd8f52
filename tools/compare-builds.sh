#!/usr/bin/env bash
# Compares the outputs of two apx binaries (a refactoring must change nothing): exact --json in
# every mode and arithmetic on the embedded models and the grid world (bounds mode at horizons
# 0 and 1 too), optimize --json, beliefs --expected (bounds mode's posteriors), the grid world's model and its
# variants, verify --json and sample. Timings ("seconds", "wall", rates) are left out.
# Usage: tools/compare-builds.sh OLD_APX NEW_APX [SHARED]   (exit 1 on any difference)
set -uo pipefail
cd "$(dirname "$0")/.."
old=$(realpath "$1"); new=$(realpath "$2"); shared=${3:-../shared}
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
strip() {  # drop timing fields and lines
  sed -E 's/"seconds": [0-9.e+-]+/"seconds": T/; /wall|seq\/s|classes\/s|ms\/iteration/d; s/[0-9]+\.[0-9]+ s\b/T s/g'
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
        "verify --json")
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
exit $diff

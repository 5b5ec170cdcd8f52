#!/usr/bin/env bash
# The optimality gap on the paper's grid world: the global optimum (apx optimize) beside the
# certified H of the published policies, apx's trained K=2 policy and random K=2 policies.
# Usage: bash tools/optimality-gap.sh [MAX_T] > table.md   (run from the repository root)
set -euo pipefail
maxT=${1:-7}
apx=./build/apx
m=models/gridworld.json
data=../shared/data
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
for s in 1 2 3 4 5; do
  "$apx" train "$m" --memory 2 --horizon 1 --iterations 0 --seed "$s" -o "$tmp/random$s.json" --log /dev/null --progress never 2>/dev/null
done
H() {  # certified H (bits, lower end, 6 decimals) of policy $1 at horizon $2
  "$apx" exact "$m" "$1" --horizon "$2" --arithmetic interval --precision 53 --no-gradient --json --progress never \
    | python3 -c 'import json,sys; e=json.load(sys.stdin)["entropy"]; print("%.6f" % float(e["lower"]))'
}
echo "| T | global optimum (double) | published final | published initial | apx trained (K=2) | best of 5 random K=2 |"
echo "|---|---|---|---|---|---|"
for T in $(seq 1 "$maxT"); do
  opt=$("$apx" optimize "$m" --horizon "$T" --arithmetic double --json --table "" --progress never \
        | python3 -c 'import json,sys; print("%.6f" % float(json.load(sys.stdin)["optimum"]["lower"]))')
  best=9
  for s in 1 2 3 4 5; do
    v=$(H "$tmp/random$s.json" "$T")
    best=$(python3 -c "print(min($best, $v))")
  done
  echo "| $T | $opt | $(H $data/published-final-policy.json $T) | $(H $data/published-initial-policy.json $T) | $(H models/gridworld-apx-trained.json $T) | $(python3 -c "print('%.6f' % $best)") |"
done

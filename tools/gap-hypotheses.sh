#!/bin/bash
# Which variant of the grid world did the published run estimate? For each variant (built with
# `apx gridworld`), `apx crosscheck` compares the run's logged entropies with apx's sampled H of
# the same policies on that variant, and this prints one Markdown row per variant.
# Usage: tools/gap-hypotheses.sh [APX] [SHARED] [SAMPLES]   (defaults: build/apx, ../shared, 20000)
set -u
apx=${1:-build/apx}
shared=${2:-../shared}
samples=${3:-20000}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

row() {  # row NAME HORIZON [apx gridworld options...]
  local name=$1 T=$2
  shift 2
  if ! "$apx" gridworld "$@" -o "$work/model.json" 2>"$work/err"; then
    echo "| $name | (model not built: $(head -c 200 "$work/err")) | | | |"
    return
  fi
  "$apx" crosscheck "$work/model.json" --horizon "$T" --samples "$samples" \
    --trajectory "$shared/data/published-policy-trajectory.json" \
    --curve "$shared/data/published-entropy-curve.csv" --csv "$work/run.csv" >"$work/out" 2>&1
  local gap outside chi p
  gap=$(sed -n 's/^mean of published - apx \([^ ]*\).*/\1/p' "$work/out")
  outside=$(sed -n 's/.*|z| > [^ ]* for \([0-9]* of [0-9]*\).*/\1/p' "$work/out")
  chi=$(sed -n 's/^sum of z^2 \([^ ]*\) .*/\1/p' "$work/out")
  p=$(sed -n 's/.*P(larger) = \([^)]*\)).*/\1/p' "$work/out")
  echo "| $name | $gap | $outside | $chi | $p |"
}

echo "| variant (T = 10 unless named) | mean published - apx (bits) | \|z\| > 2.58 | sum of z^2 (100 policies) | P(chi-square larger) |"
echo "|---|---|---|---|---|"
row "the paper's model as gridworld.md pairs it: (3,0) 0.1, (0,3) 0.4, (5,2) 0.5" 10
row "the same, T = 9" 9
row "the same, T = 11" 11
row "priors (3,0) 0.4, (0,3) 0.1, (5,2) 0.5: the paper's text, type 1 = (0,3)" 10 --starts "3,0:2/5 0,3:1/10 5,2:1/2"
row "priors (3,0) 0.5, (0,3) 0.1, (5,2) 0.4" 10 --starts "3,0:1/2 0,3:1/10 5,2:2/5"
row "priors (3,0) 0.1, (0,3) 0.5, (5,2) 0.4" 10 --starts "3,0:1/10 0,3:1/2 5,2:2/5"
row "priors (3,0) 0.5, (0,3) 0.4, (5,2) 0.1" 10 --starts "3,0:1/2 0,3:2/5 5,2:1/10"
row "priors (3,0) 0.4, (0,3) 0.5, (5,2) 0.1" 10 --starts "3,0:2/5 0,3:1/2 5,2:1/10"
row "uniform prior 1/3 each" 10 --starts "3,0:1/3 0,3:1/3 5,2:1/3"
row "start cells with i and j swapped: (0,3) 0.1, (3,0) 0.4, (2,5) 0.5" 10 --starts "0,3:1/10 3,0:2/5 2,5:1/2"
row "robot temperature 0.1" 10 --temperature 0.1
row "slip 1/20 each side" 10 --slip 1/20
row "slip 1/5 each side" 10 --slip 1/5
row "detection 4/5" 10 --detection 4/5
row "detection 1" 10 --detection 1
row "robot moves by the previous state's action (--robot-lag)" 10 --robot-lag

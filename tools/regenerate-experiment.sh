#!/usr/bin/env bash
# Regenerates every paper-scale number of the grid-world experiment: the model, apx's trained
# policy, Fig. 2a-d, certified H and gradient at T=10, the optimum, the gap table, X.1/X.3, the
# cross-checks. Each command's output, wall time and peak memory go to figures/regen/NAME.txt
# (the README quotes them); figures and CSVs go to figures/ as before.
# Usage: tools/regenerate-experiment.sh [APX] [SHARED] [STEP...]   (defaults build/apx, ../shared, all steps)
# About 50 minutes on a 2-core machine (most of it the gap table and the certified cross-checks).
set -euo pipefail
cd "$(dirname "$0")/.."
apx=$(realpath "${1:-build/apx}")
shared=$(realpath "${2:-../shared}")
shift $(( $# >= 2 ? 2 : $# ))
steps=("$@")
[ ${#steps[@]} -eq 0 ] && steps=(model train certified optimum gap beliefs gd verify sample textpriors crosscheck)
data=$shared/data
out=figures/regen
mkdir -p "$out"

run() {  # run NAME command...: stdout+stderr to figures/regen/NAME.txt, with the command, time and memory
  local name=$1
  shift
  echo "== $name: $*" >&2
  {
    # the command as a shell would read it back (quoted arguments stay quoted)
    echo "\$ $(printf '%q ' "$@" | sed 's/ $//')" | sed "s#$apx#./build/apx#g; s#$shared#../shared#g"
    /usr/bin/time -f "[wall %e s, peak memory %M KB]" "$@" 2>&1 | sed "s#$shared#../shared#g" || echo "[exit $?]"
  } >"$out/$name.txt"
  tail -1 "$out/$name.txt" >&2
}

for step in "${steps[@]}"; do
  case $step in
  model)
    "$apx" gridworld -o models/gridworld.json ;;
  train)  # Fig. 2a and apx's own trained policy
    run train "$apx" train models/gridworld.json --memory 2 --horizon 10 --samples 2000 --step 0.5 \
      --iterations 2000 --seed 1 -o models/gridworld-apx-trained.json \
      --log figures/fig2a-apx-train-log.csv --plot figures/fig2a-convergence \
      --compare "$data/published-entropy-curve.csv" --compare-title "published run (its log)" ;;
  certified)  # certified H and gradient (bounds mode)
    for T in 6 8 9 10; do
      run "certified-final-T$T" "$apx" exact models/gridworld.json "$data/published-final-policy.json" --horizon $T --mode bounds --json
    done
    run certified-initial-T10 "$apx" exact models/gridworld.json "$data/published-initial-policy.json" --horizon 10 --mode bounds --json
    run certified-trained-T10 "$apx" exact models/gridworld.json models/gridworld-apx-trained.json --horizon 10 --mode bounds --json ;;
  optimum)
    for T in 3 5 7 8 9 10; do
      run "optimum-T$T" "$apx" optimize models/gridworld.json --horizon $T --arithmetic interval --threads 2 --json \
        --table /tmp/apx-optimal-policy.json
    done ;;
  gap)
    run gap "$apx" gap models/gridworld.json --horizon-max 10 \
      --policy "published final=$data/published-final-policy.json" \
      --policy "published initial=$data/published-initial-policy.json" \
      --policy "apx trained (K=2)=models/gridworld-apx-trained.json" \
      --random 5 --csv figures/optimality-gap.csv --plot figures/optimality-gap ;;
  beliefs)  # Fig. 2b-d, single trajectories and the certified expected posteriors
    for K in 1 2 3; do
      run "beliefs-type$K" "$apx" beliefs models/gridworld.json "$data/published-final-policy.json" --horizon 9 --type $K --seed 1 \
        --compare figures/gridworld-best-random.json --label "min-entropy (published final)" --compare-label "best of 5 random" \
        --csv figures/fig2-type$K.csv --plot figures/fig2-type$K
    done
    run beliefs-expected "$apx" beliefs models/gridworld.json "$data/published-final-policy.json" --horizon 9 --expected \
      --compare figures/gridworld-best-random.json --label "min-entropy" --compare-label "best random" \
      --csv figures/fig2-expected.csv --plot figures/fig2-expected ;;
  gd)  # exact against sampled gradient descent at T=6
    run gd-sampled "$apx" train models/gridworld.json --horizon 6 --log figures/gd-sampled-T6.csv -o /tmp/apx-gd-sampled.json
    run gd-exact "$apx" train models/gridworld.json --horizon 6 --gradient exact --log figures/gd-exact-T6.csv -o /tmp/apx-gd-exact.json \
      --plot figures/gd-exact-vs-sampled --compare figures/gd-sampled-T6.csv --compare-title "sampled gradient (M = 2000)"
    run gd-sampled-certified "$apx" exact models/gridworld.json /tmp/apx-gd-sampled.json --horizon 6 --mode bounds --json
    run gd-exact-certified "$apx" exact models/gridworld.json /tmp/apx-gd-exact.json --horizon 6 --mode bounds --json ;;
  verify)
    run verify "$apx" verify --json ;;
  sample)
    run sample-final "$apx" sample models/gridworld.json "$data/published-final-policy.json" --horizon 10 --batches 20 --threads 2 ;;
  textpriors)  # the variant with the paper's text priors: apx's run on it and its certified cross-check
    # the variant's model, made first and recorded at the top of both stored outputs, so that a rerun
    # of either (tools/readme_check.py --all) makes the file it reads
    model=("$apx" gridworld --starts "3,0:2/5 0,3:1/10 5,2:1/2" -o /tmp/apx-gridworld-text-priors.json)
    prelude=$({ echo '$ ./build/apx gridworld --starts "3,0:2/5 0,3:1/10 5,2:1/2" -o /tmp/apx-gridworld-text-priors.json'
                "${model[@]}" 2>&1; })
    run train-text-priors "$apx" train /tmp/apx-gridworld-text-priors.json --memory 2 --horizon 10 --samples 2000 --step 0.5 \
      --iterations 2000 --seed 1 -o /tmp/apx-text-priors-trained.json \
      --log figures/fig2a-text-priors-log.csv --plot figures/fig2a-text-priors \
      --compare "$data/published-entropy-curve.csv" --compare-title "published run (its log)"
    run crosscheck-text-priors "$apx" crosscheck /tmp/apx-gridworld-text-priors.json --horizon 10 --threads 2 \
      --trajectory "$data/published-policy-trajectory.json" \
      --curve "$data/published-entropy-curve.csv" --certify-every 5 --certify-merge-bits 12 \
      --plot figures/crosscheck-text-priors --csv figures/crosscheck-text-priors.csv
    for name in train-text-priors crosscheck-text-priors; do
      { echo "$prelude"; cat "$out/$name.txt"; } >"$out/$name.txt.new" && mv "$out/$name.txt.new" "$out/$name.txt"
    done ;;
  crosscheck)  # the published run against the paper's model, certified every 5th policy
    run crosscheck-published "$apx" crosscheck models/gridworld.json --horizon 10 --threads 2 \
      --trajectory "$data/published-policy-trajectory.json" \
      --curve "$data/published-entropy-curve.csv" --certify-every 5 --certify-merge-bits 12 \
      --plot figures/crosscheck-published-run --csv figures/crosscheck-published-run.csv ;;
  *) echo "unknown step $step" >&2; exit 2 ;;
  esac
done

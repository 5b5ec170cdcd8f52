#!/usr/bin/env bash
# Quick start: install dependencies, build Release, run the main job on the embedded models.
set -euo pipefail
cd "$(dirname "$0")/.."
bash tools/deps.sh
bash tools/build.sh
for pair in prop1:prop1-policy binary-symmetric:binary-symmetric-policy erasure:erasure-policy \
            two-sensors:two-sensors-policy reset-erasure:reset-erasure-policy memory2:memory2-policy \
            memory2:memory2-logits; do
  model=${pair%%:*}; policy=${pair##*:}
  echo "== apx exact models/$model.json models/$policy.json --horizon 3"
  ./build/apx exact "models/$model.json" "models/$policy.json" --horizon 3
  echo
done
echo "== a published POMDP: tiger.symbolic.pomdp imported (apx import), 20 file steps"
./build/apx exact models/tiger.json models/tiger-policy.json --horizon 39 --no-gradient
echo
if [ -f ../shared/data/published-final-policy.json ]; then
  echo "== the paper's grid world: certified H at T=6 for the published final policy"
  ./build/apx exact models/gridworld.json ../shared/data/published-final-policy.json --horizon 6 \
    --arithmetic interval --precision 53 --no-gradient
  echo
fi
echo "== apx verify (the paper's claims checked so far)"
./build/apx verify

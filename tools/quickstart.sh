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
echo "== apx verify (the paper's claims checked so far)"
./build/apx verify

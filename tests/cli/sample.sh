#!/usr/bin/env bash
# CLI tests: sample and crosscheck of estimates. Usage: sample.sh APX SOURCE_DIR (ctest: cli-sample).
source "$(dirname "$0")/common.sh"

"$apx" sample "$m/memory2.json" "$m/memory2-logits.json" --horizon 3 --samples 500 --batches 40 >"$tmp/est.csv"
"$apx" sample "$m/memory2.json" "$m/memory2-logits.json" --horizon 3 --samples 500 --batches 40 --threads 2 >"$tmp/est2.csv"
check "sample: identical CSV for 1 and 2 threads" "cmp -s $tmp/est.csv $tmp/est2.csv"
"$apx" crosscheck "$m/memory2.json" "$m/memory2-logits.json" --horizon 3 --estimates "$tmp/est.csv" >"$tmp/out" 2>&1
check "crosscheck: apx's own unbiased estimates are consistent (exit 0)" "[ $? -eq 0 ] && grep -q '^CONSISTENT' $tmp/out"
awk -F, 'NR==1{print; next}{printf "%s,%s,%.17g,%s\n",$1,$2,$3+0.02,$4}' "$tmp/est.csv" >"$tmp/biased.csv"
"$apx" crosscheck "$m/memory2.json" "$m/memory2-logits.json" --horizon 3 --estimates "$tmp/biased.csv" >"$tmp/out" 2>&1
check "crosscheck: estimates biased by 0.02 are inconsistent (exit 1)" "[ $? -eq 1 ] && grep -q INCONSISTENT $tmp/out"
finish

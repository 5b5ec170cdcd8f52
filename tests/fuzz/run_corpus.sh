#!/usr/bin/env bash
# ctest's fuzz check of one harness: every file of its corpus (the seeds and each crash found,
# fixed since), then a fixed-seed run of RUNS inputs on a scratch copy, so that a regression
# shows. A count, not a time: the same inputs on every machine (APX_FUZZ_RUNS overrides it;
# tools/sanitize.sh --all runs 20000).
# Usage: run_corpus.sh HARNESS CORPUS_DIR RUNS
set -euo pipefail
harness=$1 corpus=$2 runs=${APX_FUZZ_RUNS:-${3:-5000}}
[ -d "$corpus" ] && [ -n "$(ls -A "$corpus")" ] || { echo "no corpus at $corpus"; exit 1; }
scratch=$(mktemp -d)
trap 'rm -rf "$scratch"' EXIT
here=$PWD
cd "$scratch"  # crash-* files land here, not in the source tree
"$harness" -runs=0 "$corpus"/*  # each file once (and no mutation)
cp -r "$corpus" "$scratch/corpus"
set +e
"$harness" -seed=1 -runs="$runs" -timeout=10 -rss_limit_mb=2048 -max_len=4096 -print_final_stats=1 \
  "$scratch/corpus" >"$scratch/log" 2>&1
rc=$?
set -e
if [ $rc -ne 0 ]; then
  # the whole report (the sanitizer's or libFuzzer's), and the input that failed kept beside
  # the test's working folder (fuzz-findings/), since the scratch folder goes at exit
  grep -v '^#[0-9]' "$scratch/log" | tail -n 80
  mkdir -p "$here/fuzz-findings"
  for f in crash-* timeout-* oom-* leak-*; do [ -e "$f" ] && cp "$f" "$here/fuzz-findings/$(basename "$harness")-$f" && echo "kept $here/fuzz-findings/$(basename "$harness")-$f"; done
else
  tail -n 12 "$scratch/log"
fi
exit $rc

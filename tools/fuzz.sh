#!/usr/bin/env bash
# Runs every libFuzzer harness (tests/fuzz/) for SECONDS each, one after another, under
# AddressSanitizer + UndefinedBehaviorSanitizer (the build-fuzz/ folder: clang 14, built here
# when missing). Each harness's working corpus is build-fuzz/corpus/NAME, seeded from
# tests/fuzz/corpus/NAME; a crash, leak, timeout or sanitizer report stops the run, is saved
# under build-fuzz/crashes/NAME/ and fails the script. Once fixed, copy the input into
# tests/fuzz/corpus/NAME: ctest runs every corpus file (tests/fuzz/run_corpus.sh).
# Prints, per harness: executions, executions per second, coverage (edges, features), corpus.
# Usage: tools/fuzz.sh [SECONDS] [NAME...]   (default 60 s; names: model policy trajectory
#        numbers pomdp drn). --merge as the first argument instead minimises each working
#        corpus into tests/fuzz/corpus/NAME (what CI's corpus runs start from).
set -euo pipefail
cd "$(dirname "$0")/.."
merge=0
if [ "${1:-}" = --merge ]; then merge=1; shift; fi
seconds="${1:-60}"; shift || true
names=("$@"); [ ${#names[@]} -gt 0 ] || names=(model policy trajectory numbers pomdp drn)
source tools/sanitizers/common.sh
[ -x build-fuzz/tests/fuzz/fuzz_model ] || configure_address_build
cmake --build build-fuzz -j"$(nproc)" --target $(printf 'fuzz_%s ' "${names[@]}") >/dev/null
printf '%-11s %12s %10s %8s %9s %8s  %s\n' harness executions "exec/s" edges features corpus result
status=0
for name in "${names[@]}"; do
  bin=$PWD/build-fuzz/tests/fuzz/fuzz_$name
  corpus=$PWD/build-fuzz/corpus/$name; crashes=$PWD/build-fuzz/crashes/$name
  mkdir -p "$corpus" "$crashes"
  cp -n tests/fuzz/corpus/"$name"/* "$corpus"/ 2>/dev/null || true
  if [ $merge -eq 1 ]; then
    rm -rf "$corpus.min"; mkdir -p "$corpus.min"
    "$bin" -merge=1 -max_len=4096 "$corpus.min" "$corpus" 2>/dev/null
    rm -f tests/fuzz/corpus/"$name"/*; cp "$corpus.min"/* tests/fuzz/corpus/"$name"/
    echo "$name: $(ls "$corpus.min" | wc -l) inputs into tests/fuzz/corpus/$name"
    continue
  fi
  log=$PWD/build-fuzz/fuzz-$name.log
  set +e
  (cd "$crashes" && "$bin" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 -max_len=4096 \
     -print_final_stats=1 "$corpus" >"$log" 2>&1)
  rc=$?
  set -e
  execs=$(grep -o 'stat::number_of_executed_units: *[0-9]*' "$log" | grep -o '[0-9]*$' || echo 0)
  rate=$(grep -o 'stat::average_exec_per_sec: *[0-9]*' "$log" | grep -o '[0-9]*$' || echo 0)
  last=$(grep -E '^#[0-9]+' "$log" | tail -n 1)
  cov=$(grep -o 'cov: [0-9]*' <<<"$last" | grep -o '[0-9]*' || echo ?)
  ft=$(grep -o 'ft: [0-9]*' <<<"$last" | grep -o '[0-9]*' || echo ?)
  result=ok; [ $rc -eq 0 ] || { result="FAILED (rc $rc): $log, input in $crashes"; status=1; }
  printf '%-11s %12s %10s %8s %9s %8s  %s\n' "$name" "$execs" "$rate" "$cov" "$ft" "$(ls "$corpus" | wc -l)" "$result"
done
exit $status

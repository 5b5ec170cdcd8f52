#!/usr/bin/env bash
# Resumable runs: apx train --checkpoint, stopped by SIGINT or SIGKILL at several points and
# resumed with --resume, writes the final policy of the uninterrupted run byte for byte, and its
# log (the wall-time column aside); a checkpoint of another run is refused naming the input.
# Usage: resume_test.sh APX SOURCE_DIR
set -u
apx=$1; m=$2/models; fail=0
check() { if ! eval "$2"; then echo "FAIL: $1"; fail=1; else echo "ok: $1"; fi; }
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
train=(train "$m/memory2.json" --horizon 3 --memory 2 --iterations 6000 --samples 400 --seed 7 --progress never)
"$apx" "${train[@]}" --log "$tmp/ref.csv" --output "$tmp/ref.json" >/dev/null 2>&1
check "the uninterrupted run" "[ $? -eq 0 ] && [ -s $tmp/ref.json ]"
cut -d, -f1-4 "$tmp/ref.csv" >"$tmp/ref4.csv"
at() { python3 -c "import json; print(json.load(open('$tmp/ck.json'))['state']['iteration'])" 2>/dev/null || echo 0; }
# stopped once the checkpoint has reached an iteration (it is saved about once a second)
for stop in INT:1 KILL:500 INT:1000; do
  sig=${stop%%:*}; reach=${stop#*:}
  rm -f "$tmp/ck.json" "$tmp/out.json" "$tmp/out.csv"
  "$apx" "${train[@]}" --threads 2 --checkpoint "$tmp/ck.json" --log "$tmp/out.csv" --output "$tmp/out.json" >/dev/null 2>&1 &
  pid=$!
  while kill -0 "$pid" 2>/dev/null && [ "$(at)" -lt "$reach" ]; do sleep 0.1; done
  kill -"$sig" "$pid" 2>/dev/null; wait "$pid" 2>/dev/null
  done_before=$(at)
  "$apx" "${train[@]}" --checkpoint "$tmp/ck.json" --resume --log "$tmp/out.csv" --output "$tmp/out.json" >/dev/null 2>"$tmp/err"
  rc=$?
  cut -d, -f1-4 "$tmp/out.csv" >"$tmp/out4.csv" 2>/dev/null
  check "SIG$sig once the checkpoint reached $reach (it holds $done_before of 6000), resumed: the same policy and log" \
    "[ $rc -eq 0 ] && [ $done_before -ge $reach ] && [ $done_before -lt 6000 ] && cmp -s $tmp/ref.json $tmp/out.json && cmp -s $tmp/ref4.csv $tmp/out4.csv"
done
# a checkpoint of another run
"$apx" "${train[@]}" --step 0.25 --checkpoint "$tmp/ck.json" --resume --log "$tmp/x.csv" --output "$tmp/x.json" >/dev/null 2>"$tmp/err"
check "--resume with another --step: exit 2 naming the options" "[ $? -eq 2 ] && grep -q 'another options' $tmp/err && grep -q 'step 0.25' $tmp/err"
"$apx" train "$m/two-sensors.json" --horizon 3 --memory 2 --iterations 6000 --samples 400 --seed 7 --checkpoint "$tmp/ck.json" --resume \
  --log "$tmp/x.csv" --output "$tmp/x.json" >/dev/null 2>"$tmp/err"
check "--resume with another model: exit 2 naming the model" "[ $? -eq 2 ] && grep -q 'another.*model' $tmp/err"
"$apx" "${train[@]}" --resume --log "$tmp/x.csv" --output "$tmp/x.json" >/dev/null 2>"$tmp/err"
check "--resume without --checkpoint: exit 2" "[ $? -eq 2 ] && grep -q -- '--checkpoint' $tmp/err"
exit $fail

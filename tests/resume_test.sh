#!/usr/bin/env bash
# Resumable runs: apx train, apx crosscheck --trajectory --certify-every, apx gap, and bounds
# mode's and the optimum's levels (apx exact --mode bounds, apx optimize) with --checkpoint,
# stopped by SIGINT or SIGKILL at several points and resumed with --resume, write the outputs of
# the uninterrupted run byte for byte (wall times aside); a checkpoint of another run, or a
# damaged one, is refused naming what differs.
# Usage: resume_test.sh APX SOURCE_DIR
set -u
apx=$1; m=$2/models; fail=0
check() { if ! eval "$2"; then echo "FAIL: $1"; fail=1; else echo "ok: $1"; fi; }
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
train=(train "$m/memory2.json" --horizon 6 --memory 2 --iterations 15000 --samples 1000 --seed 7 --progress never)
"$apx" "${train[@]}" --log "$tmp/ref.csv" --output "$tmp/ref.json" >/dev/null 2>&1
check "the uninterrupted run" "[ $? -eq 0 ] && [ -s $tmp/ref.json ]"
cut -d, -f1-4 "$tmp/ref.csv" >"$tmp/ref4.csv"
at() { python3 -c "import json; print(json.load(open('$tmp/ck.json'))['state']['iteration'])" 2>/dev/null || echo 0; }
# stopped once the checkpoint has reached an iteration (it is saved about once a second)
for stop in INT:1 KILL:5000 INT:10000; do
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
  check "SIG$sig once the checkpoint reached $reach (it holds $done_before of 15000), resumed: the same policy and log" \
    "[ $rc -eq 0 ] && [ $done_before -ge $reach ] && [ $done_before -lt 15000 ] && cmp -s $tmp/ref.json $tmp/out.json && cmp -s $tmp/ref4.csv $tmp/out4.csv"
done
# a checkpoint of another run
"$apx" "${train[@]}" --step 0.25 --checkpoint "$tmp/ck.json" --resume --log "$tmp/x.csv" --output "$tmp/x.json" >/dev/null 2>"$tmp/err"
check "--resume with another --step: exit 2 naming the options" "[ $? -eq 2 ] && grep -q 'another options' $tmp/err && grep -q 'step 0.25' $tmp/err"
"$apx" train "$m/two-sensors.json" --horizon 6 --memory 2 --iterations 15000 --samples 1000 --seed 7 --checkpoint "$tmp/ck.json" --resume \
  --log "$tmp/x.csv" --output "$tmp/x.json" >/dev/null 2>"$tmp/err"
check "--resume with another model: exit 2 naming the model" "[ $? -eq 2 ] && grep -q 'another.*model' $tmp/err"
"$apx" "${train[@]}" --resume --log "$tmp/x.csv" --output "$tmp/x.json" >/dev/null 2>"$tmp/err"
check "--resume without --checkpoint: exit 2" "[ $? -eq 2 ] && grep -q -- '--checkpoint' $tmp/err"

# stop_and_resume NAME TOTAL STOPS CMD...: runs CMD --checkpoint ck.json, stops it with each
# SIG:N of STOPS once the checkpoint holds N units (rows), resumes it, and compares its stdout
# and out.csv with ref.out and ref.csv (the uninterrupted run's).
rows() { python3 -c "import json; print(len(json.load(open('$tmp/ck.json'))['state']['rows']))" 2>/dev/null || echo 0; }
stop_and_resume() {
  local name=$1 total=$2 stops=$3; shift 3
  for stop in $stops; do
    sig=${stop%%:*}; reach=${stop#*:}
    rm -f "$tmp/ck.json" "$tmp/out.csv"
    "$@" --csv "$tmp/out.csv" --checkpoint "$tmp/ck.json" >/dev/null 2>&1 &
    pid=$!
    while kill -0 "$pid" 2>/dev/null && [ "$(rows)" -lt "$reach" ]; do sleep 0.05; done
    kill -"$sig" "$pid" 2>/dev/null; wait "$pid" 2>/dev/null
    done_before=$(rows)
    "$@" --csv "$tmp/out.csv" --checkpoint "$tmp/ck.json" --resume >"$tmp/out.out" 2>"$tmp/err"
    sed -i "s|$tmp/out.csv|$tmp/ref.csv|" "$tmp/out.out"
    check "$name: SIG$sig once the checkpoint held $reach (it holds $done_before of $total), resumed: the same output and table" \
      "[ $done_before -ge $reach ] && [ $done_before -lt $total ] && cmp -s $tmp/ref.out $tmp/out.out && cmp -s $tmp/ref.csv $tmp/out.csv"
  done
}

# a published run's 40 policies, every third certified
python3 - "$m/memory2-logits.json" "$tmp" <<'PY'
import json, random, sys
p = json.load(open(sys.argv[1]))
random.seed(3)
its = [{"iteration": 10 * i, "rows": [dict(r, values={a: str(round(random.random(), 3)) for a in r["values"]}) for r in p["rows"]]}
       for i in range(40)]
json.dump({"format": "apx-policy-trajectory/1", "memory": p["memory"], "parameterization": "logits", "iterations": its},
          open(sys.argv[2] + "/traj.json", "w"))
open(sys.argv[2] + "/curve.csv", "w").write("iteration,entropy\n" + "".join(f"{10 * i + 1},0.9\n" for i in range(40)))
PY
cross=("$apx" crosscheck "$m/memory2.json" --horizon 6 --trajectory "$tmp/traj.json" --curve "$tmp/curve.csv" --certify-every 3 --samples 200000)
"${cross[@]}" --csv "$tmp/ref.csv" >"$tmp/ref.out" 2>/dev/null
check "crosscheck: the uninterrupted run (exit 1: the made-up log is inconsistent)" "[ $? -eq 1 ] && grep -q 'certified H for 14 policies' $tmp/ref.out"
stop_and_resume crosscheck 40 "INT:3 KILL:20" "${cross[@]}"
cp "$tmp/curve.csv" "$tmp/curve.saved"; echo "401,0.8" >>"$tmp/curve.csv"  # the log, changed since
"${cross[@]}" --csv "$tmp/x.csv" --checkpoint "$tmp/ck.json" --resume >/dev/null 2>"$tmp/err"
check "crosscheck --resume with a changed --curve file: exit 2 naming the curve" "[ $? -eq 2 ] && grep -q 'another curve' $tmp/err"
mv "$tmp/curve.saved" "$tmp/curve.csv"

gap=("$apx" gap "$m/memory2.json" --horizon-max 7 --random 3 --random-memory 2 --policy "given=$m/memory2-logits.json" --json)
"${gap[@]}" --csv "$tmp/ref.csv" >"$tmp/ref.out" 2>/dev/null
check "gap: the uninterrupted run" "[ $? -eq 0 ] && [ \$(wc -l <$tmp/ref.csv) -eq 8 ]"
stop_and_resume gap 7 "INT:2 KILL:5" "${gap[@]}"
"${gap[@]}" --seed 2 --csv "$tmp/x.csv" --checkpoint "$tmp/ck.json" --resume >/dev/null 2>"$tmp/err"
check "gap --resume with another --seed: exit 2 naming the options" "[ $? -eq 2 ] && grep -q 'another options' $tmp/err && grep -q 'seed 2' $tmp/err"
"${gap[@]}" --csv "$tmp/x.csv" --checkpoint "$tmp/ref.csv" --resume >/dev/null 2>"$tmp/err"
check "gap --resume from a file that is no checkpoint: exit 2" "[ $? -eq 2 ] && grep -q 'not an apx checkpoint' $tmp/err"
# Bounds mode's and the optimum's levels (--checkpoint FILE: the passes' states in FILE.lower,
# FILE.upper or FILE.double). stop_at_level NAME PASS LEVELS STOPS OUT CMD...: runs CMD
# --checkpoint ck.json, stops it with each SIG:N of STOPS once FILE records N levels of PASS,
# resumes it, and compares its stdout (the seconds aside) with ref.out and, with OUT, the file
# OUT with ref.file.
built() { grep -o "\"$1\":[0-9]*" "$tmp/ck.json" 2>/dev/null | cut -d: -f2 | grep . || echo 0; }
stop_at_level() {
  local name=$1 pass=$2 levels=$3 stops=$4 out=$5; shift 5
  for stop in $stops; do
    sig=${stop%%:*}; reach=${stop#*:}
    rm -f "$tmp"/ck.json* "$out"
    "$@" --checkpoint "$tmp/ck.json" >/dev/null 2>&1 &
    pid=$!
    while kill -0 "$pid" 2>/dev/null && [ "$(built "$pass")" -lt "$reach" ]; do sleep 0.02; done
    kill -"$sig" "$pid" 2>/dev/null; wait "$pid" 2>/dev/null
    done_before=$(built "$pass")
    "$@" --checkpoint "$tmp/ck.json" --resume 2>"$tmp/err" | grep -v '"seconds"' >"$tmp/out.out"
    same_file=true
    [ -n "$out" ] && { cmp -s "$tmp/ref.file" "$out" || same_file=false; }
    check "$name: SIG$sig once the $pass pass had built $reach levels (it had $done_before of $levels), resumed: the same output" \
      "[ $done_before -ge $reach ] && [ $done_before -lt $levels ] && cmp -s $tmp/ref.out $tmp/out.out && $same_file"
  done
}
grid=$m/gridworld.json
# T=8 (7 levels; the last takes most of the 2 s); T=7 at APX_TEST_SCALE below 1 (the same test,
# smaller: helpers.hpp)
T=8; python3 -c "import sys; sys.exit(float('${APX_TEST_SCALE:-1}') >= 1)" && T=7
levels=$((T - 1)); late=$((levels - 1))
bounds=("$apx" exact "$grid" "$m/gridworld-apx-trained.json" --horizon $T --mode bounds --arithmetic interval --json --progress never)
"${bounds[@]}" | grep -v '"seconds"' >"$tmp/ref.out"
check "exact --mode bounds: the uninterrupted run" "[ \${PIPESTATUS[0]} -eq 0 ] && grep -q '\"mode\": \"bounds\"' $tmp/ref.out"
stop_at_level "exact --mode bounds" upper $levels "INT:3 KILL:$late" "" "${bounds[@]}"
check "the passes' states beside the checkpoint" "[ -s $tmp/ck.json.lower ] && [ -s $tmp/ck.json.upper ]"
"${bounds[@]}" --threads 1 --checkpoint "$tmp/ck.json" --resume | grep -v '"seconds"' >"$tmp/out.out"
check "exact --mode bounds: resumed with another --threads, the same output" "cmp -s $tmp/ref.out $tmp/out.out"
"${bounds[@]}" --merge-bits 30 --checkpoint "$tmp/ck.json" --resume >/dev/null 2>"$tmp/err"
check "exact --resume with another --merge-bits: exit 2 naming the options" "[ \$? -eq 2 ] && grep -q 'another options' $tmp/err && grep -q 'merge bits 30' $tmp/err"
"$apx" exact "$grid" "$m/gridworld-apx-trained.json" --horizon $T --mode merged --checkpoint "$tmp/x.json" >/dev/null 2>"$tmp/err"
check "exact --checkpoint with --mode merged: exit 2" "[ \$? -eq 2 ] && grep -q 'levels of bounds mode' $tmp/err"
# a pass's file damaged, or from another run, is refused before anything is read from it
cp "$tmp/ck.json.upper" "$tmp/upper.saved"
python3 -c "import sys; f = open(sys.argv[1], 'r+b'); f.seek(4000); b = f.read(1); f.seek(4000); f.write(bytes([b[0] ^ 1]))" "$tmp/ck.json.upper"
"${bounds[@]}" --checkpoint "$tmp/ck.json" --resume >/dev/null 2>"$tmp/err"
check "exact --resume with a flipped bit in FILE.upper: exit 2, damaged" "[ \$? -eq 2 ] && grep -q 'damaged checkpoint' $tmp/err"
head -c 3000 "$tmp/upper.saved" >"$tmp/ck.json.upper"
"${bounds[@]}" --checkpoint "$tmp/ck.json" --resume >/dev/null 2>"$tmp/err"
check "exact --resume with FILE.upper cut short: exit 2, damaged" "[ \$? -eq 2 ] && grep -q 'damaged checkpoint' $tmp/err"

memory2=("$apx" exact "$m/memory2.json" "$m/memory2-logits.json" --horizon $T --mode bounds --arithmetic double --hessian --json --progress never)
"${memory2[@]}" | grep -v '"seconds"' >"$tmp/ref.out"
check "exact --mode bounds --arithmetic double --hessian: the uninterrupted run" "grep -q hessian $tmp/ref.out"
stop_at_level "exact --mode bounds --arithmetic double --hessian" double $levels "KILL:$late" "" "${memory2[@]}"
# the grid world's upper pass in place of this run's pass
"${bounds[@]}" --checkpoint "$tmp/ck.json" >/dev/null 2>&1; cp "$tmp/ck.json.upper" "$tmp/grid.upper"
"${memory2[@]}" --checkpoint "$tmp/ck.json" >/dev/null 2>&1; cp "$tmp/grid.upper" "$tmp/ck.json.double"
"${memory2[@]}" --checkpoint "$tmp/ck.json" --resume >/dev/null 2>"$tmp/err"
check "exact --resume with another run's pass file: exit 2, written by another run" "[ \$? -eq 2 ] && grep -q 'written by a run with other' $tmp/err"

optimize=("$apx" optimize "$grid" --horizon $T --arithmetic interval --table "$tmp/table.json" --json --progress never)
"${optimize[@]}" | grep -v '"seconds"' >"$tmp/ref.out"; cp "$tmp/table.json" "$tmp/ref.file"
check "optimize --arithmetic interval: the uninterrupted run" "[ -s $tmp/ref.file ] && grep -q certified $tmp/ref.out"
stop_at_level "optimize --arithmetic interval" upper $levels "INT:4 KILL:$late" "$tmp/table.json" "${optimize[@]}"
"$apx" optimize "$grid" --horizon 3 --arithmetic exact --checkpoint "$tmp/x.json" >/dev/null 2>"$tmp/err"
check "optimize --arithmetic exact --checkpoint: exit 2" "[ \$? -eq 2 ] && grep -q 'not the exact one' $tmp/err"
exit $fail

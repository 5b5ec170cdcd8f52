#!/usr/bin/env bash
# CLI tests: exact's JSON, its one-line errors (exit 2) and refusals (exit 3). Usage: errors.sh APX SOURCE_DIR (ctest: cli-errors).
source "$(dirname "$0")/common.sh"

"$apx" exact "$m/memory2.json" "$m/memory2-policy.json" --horizon 2 --json --hessian >"$tmp/out.json" 2>"$tmp/err"
check "exact --json exits 0" "[ $? -eq 0 ]"
check "stdout is one JSON object with the formats.md keys" \
  "python3 -c 'import json,sys; d=json.load(open(\"$tmp/out.json\")); assert all(k in d for k in (\"arithmetic\",\"log_base\",\"horizon\",\"sequences\",\"entropy\",\"gradient\",\"hessian\")); assert d[\"arithmetic\"]==\"exact\" and d[\"horizon\"]==2'"
"$apx" exact "$m/memory2.json" "$m/memory2-logits.json" --horizon 2 >"$tmp/sum" 2>&1
check "auto picks certified interval arithmetic for logits" "grep -q 'interval (MPFI' $tmp/sum"
"$apx" exact "$m/memory2.json" "$m/memory2-policy.json" --horizon 2 --arithmetic double >"$tmp/sum" 2>&1
check "double results say they are not certified" "grep -q 'NOT certified' $tmp/sum"
"$apx" exact "$m/prop1.json" "$m/prop1-policy.json" --horizon 1 --posterior >"$tmp/sum" 2>&1
check "posterior table" "grep -q 'P(s0|y)' $tmp/sum"
"$apx" prob "$m/prop1.json" --actions look,look --observations n,0 >"$tmp/sum" 2>&1
check "prob prints the exact P(o|a)" "grep -q '= 1/2 (exact)' $tmp/sum"

printf '{"format": "apx-model/1", "states": ["a"], "observations": ["o"], "actions": ["x"], "initial": {"a": "1"}, "transition": {"a": {"a": "0.9"}}, "emission": {"a": {"x": {"o": "1"}}}}' >"$tmp/bad.json"
"$apx" exact "$tmp/bad.json" "$m/prop1-policy.json" --horizon 1 >"$tmp/out" 2>"$tmp/err"
rc=$?
check "non-stochastic row: exit 2" "[ $rc -eq 2 ]"
check "non-stochastic row: one line naming file and path" "[ \$(wc -l <$tmp/err) -eq 1 ] && grep -q 'bad.json: at /transition/a: row sums to 9/10' $tmp/err"
"$apx" exact "$tmp/missing.json" "$m/prop1-policy.json" --horizon 1 >/dev/null 2>"$tmp/err"
check "missing file: exit 2" "[ $? -eq 2 ] && grep -q 'missing.json: cannot open' $tmp/err"
"$apx" exact "$m/prop1.json" "$m/prop1-policy.json" --horizon -1 >/dev/null 2>"$tmp/err"
check "negative horizon: exit 2" "[ $? -eq 2 ] && grep -q 'horizon' $tmp/err"
"$apx" exact "$m/memory2.json" "$m/memory2-logits.json" --horizon 1 --arithmetic exact >/dev/null 2>"$tmp/err"
check "exact with irrational logits: exit 2 with the fix" "[ $? -eq 2 ] && grep -q -- '--arithmetic interval' $tmp/err"
"$apx" exact "$m/memory2.json" "$m/memory2-policy.json" --horizon 40 --mode tree --max-work 1e6 >/dev/null 2>"$tmp/err"
check "too much work: exit 3 saying what fits" "[ $? -eq 3 ] && grep -q 'fits' $tmp/err"
timeout 60 "$apx" exact "$m/memory2.json" "$m/memory2-policy.json" --horizon 1000000 >/dev/null 2>"$tmp/err"
check "absurd horizon: refused at once with exit 3" "[ $? -eq 3 ] && grep -q 'over the limit' $tmp/err"
timeout 120 "$apx" exact "$m/memory2.json" "$m/memory2-policy.json" --horizon 60 --max-work 1e5 >/dev/null 2>"$tmp/err"
check "exploding run: merged projected past --max-work from the probe's counts, so bounds mode, past its beliefs budget bounds from the levels that fit (exit 0)" "[ $? -eq 0 ] && grep -q 'merged enumeration at horizon 60 is projected to build more than 1e15 classes' $tmp/err && grep -q 'running bounds mode instead' $tmp/err && grep -q \"bounds mode's enumeration at horizon 60 holds [0-9]* distinct beliefs at step\" $tmp/err && ! grep -q 'induction' $tmp/err && grep -q 'bounding H from the levels that fit' $tmp/err"
timeout 60 "$apx" exact "$m/memory2.json" "$m/memory2-policy.json" --horizon 60 --mode merged --max-work 1e5 >/dev/null 2>"$tmp/err"
check "exploding merged run over --max-work: refused (exit 3) by the classes it built, naming the depth that fits" "[ $? -eq 3 ] && grep -q 'built more than 100000 classes' $tmp/err && grep -q 'a horizon below 7 fits' $tmp/err"
timeout 60 "$apx" exact "$m/memory2.json" "$m/memory2-policy.json" --horizon 40 --mode merged --max-work 1e15 --max-seconds 1 >/dev/null 2>"$tmp/err"
check "--max-seconds: a run of hours stops at the wall-clock limit (exit 3), saying so" "[ $? -eq 3 ] && grep -q 'stopped after [0-9]* s, at --max-seconds 1' $tmp/err"
"$apx" exact "$m/memory2.json" "$m/memory2-policy.json" --horizon 2 --max-seconds -1 >/dev/null 2>"$tmp/err"
check "--max-seconds -1: exit 2 saying 0 is no limit" "[ $? -eq 2 ] && grep -q '0: no limit' $tmp/err"
"$apx" exact /dev/zero "$m/prop1-policy.json" --horizon 1 >/dev/null 2>"$tmp/err"
check "a device as the model: exit 2" "[ $? -eq 2 ] && grep -q 'not a regular file' $tmp/err"
for bad in "--horizon 0x10" "--horizon ''" "--horizon 1.5" "--horizon 2 --max-work nan" "--horizon 2 --threads -1" "--horizon 2 --bogus"; do
  eval "\"$apx\" exact \"$m/prop1.json\" \"$m/prop1-policy.json\" $bad" >/dev/null 2>"$tmp/err"
  check "bad option ($bad): exit 2, one line" "[ $? -eq 2 ] && [ \$(wc -l <$tmp/err) -eq 1 ] && grep -q '^apx: error: ' $tmp/err"
done
printf '{"format": "apx-policy/1", "memory": 0, "memory": 1}' >"$tmp/dup-policy.json"
"$apx" exact "$m/prop1.json" "$tmp/dup-policy.json" --horizon 1 >/dev/null 2>"$tmp/err"
check "duplicate key: exit 2 naming it" "[ $? -eq 2 ] && grep -q 'dup-policy.json: at /memory: duplicate key' $tmp/err"
"$apx" exact /tmp "$m/prop1-policy.json" --horizon 1 >/dev/null 2>"$tmp/err"
check "a directory as the model: exit 2" "[ $? -eq 2 ] && grep -q 'is a directory' $tmp/err"
printf '{"format": "apx-policy/1", "memory": 8}' >"$tmp/k8.json"
timeout 60 "$apx" exact "$m/memory2.json" "$tmp/k8.json" --horizon 1 --hessian >/dev/null 2>"$tmp/err"
check "a Hessian too large for memory: refused with exit 3" "[ $? -eq 3 ] && grep -q 'drop --hessian' $tmp/err"
finish

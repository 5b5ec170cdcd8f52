#!/usr/bin/env bash
# The command line: JSON on stdout only, one-line errors with exit code 2, refusals with 3.
set -u
apx=$1; src=$2; m=$src/models; fail=0
check() { if ! eval "$2"; then echo "FAIL: $1"; fail=1; else echo "ok: $1"; fi; }
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT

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
timeout 60 "$apx" exact "$m/memory2.json" "$m/memory2-policy.json" --horizon 60 >/dev/null 2>"$tmp/err"
check "exploding run: auto mode's probe projects merged and bounds mode past the budget, refused (exit 3) at once" "[ $? -eq 3 ] && grep -q 'merged enumeration at horizon 60 is projected to' $tmp/err && grep -q 'bounds mode at horizon 60 is projected to take' $tmp/err"
timeout 60 "$apx" exact "$m/memory2.json" "$m/memory2-policy.json" --horizon 60 --mode merged --max-seconds 100000 --max-work 1e5 >/dev/null 2>"$tmp/err"
check "exploding merged run over --max-work: refused by the projection with exit 3" "[ $? -eq 3 ] && grep -q 'projected to need' $tmp/err"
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
(cd "$src" && "$apx" verify --json --cases 10 --general-cases 8 --max-horizon 2 --report "$tmp/report.md") >"$tmp/v.json" 2>"$tmp/err"
check "this test needs ../shared/paper/claims.md beside the repository (the project's shared folder)" "[ -f $src/../shared/paper/claims.md ]"
check "verify --json lists every claim id of claims.md" \
  "python3 -c 'import json,re; ids=set(re.findall(r\"\\*\\*([A-Z][A-Za-z0-9.]*)\\*\\*\", open(\"$src/../shared/paper/claims.md\").read()))-{\"HOLDS\",\"REFUTED\",\"INCONCLUSIVE\"}|{\"G.1\",\"G.2\",\"G.3\"}; got={c[\"id\"] for c in json.load(open(\"$tmp/v.json\"))[\"claims\"]}; missing=ids-got; assert not missing, missing'"
check "verify writes a Markdown report with the refuted claims' counterexamples" "grep -q '## P3.d: counterexample' $tmp/report.md"
check "verify --json: the statistical and experiment verdicts (E.1, E.2 hold; X.1 refuted; X.2, X.3 inconclusive)" \
  "python3 -c 'import json; d={c[\"id\"]: c[\"verdict\"] for c in json.load(open(\"$tmp/v.json\"))[\"claims\"] if c[\"class\"]==\"paper\"}; assert (d[\"E.1\"], d[\"E.2\"], d[\"X.1\"], d[\"X.2\"], d[\"X.3\"]) == (\"HOLDS\", \"HOLDS\", \"REFUTED\", \"INCONCLUSIVE\", \"INCONCLUSIVE\"), d'"
check "verify --json: general POMDPs checked separately for the claims that carry over (P2.a, T1, E.1 hold there; X.1 and P1.example are the paper class's only)" \
  "python3 -c 'import json; d={(c[\"id\"], c[\"class\"]): c[\"verdict\"] for c in json.load(open(\"$tmp/v.json\"))[\"claims\"]}; assert all(d[(i, \"general\")]==\"HOLDS\" for i in (\"P2.a\", \"T1\", \"E.1\")) and (\"X.1\", \"general\") not in d and (\"P1.example\", \"general\") not in d and d[(\"P3.d\", \"general\")]==\"REFUTED\", d'"
check "verify --json: exit 0, P3.d refuted, P2.a holds" \
  "python3 -c 'import json; d={c[\"id\"]: c[\"verdict\"] for c in json.load(open(\"$tmp/v.json\"))[\"claims\"] if c[\"class\"]==\"paper\"}; assert d[\"P3.d\"]==\"REFUTED\" and d[\"P2.a\"]==\"HOLDS\"'"
cat >"$tmp/vals.json" <<'VALS'
{"entropy": 0.1654957511492530,
 "gradient": [{"history": [], "action": "look-a", "value": -0.19798703032111537},
              {"history": [], "action": "look-c", "value": 0.1979870303211}]}
VALS
"$apx" check-values "$m/two-sensors.json" "$m/two-sensors-policy.json" --horizon 3 --values "$tmp/vals.json" >"$tmp/out" 2>&1
check "check-values: within 1e-12 passes (exit 0), worst first" "[ $? -eq 0 ] && grep -q PASS $tmp/out && head -5 $tmp/out | tail -1 | grep -q look-c"
"$apx" check-values "$m/two-sensors.json" "$m/two-sensors-policy.json" --horizon 3 --values "$tmp/vals.json" --tolerance 1e-15 >"$tmp/out" 2>&1
check "check-values: outside the tolerance exits 1" "[ $? -eq 1 ] && grep -q OUTSIDE $tmp/out"
printf '{"entropy": "abc"}' >"$tmp/badvals.json"
printf '{"entropy": 0.1654957511492530, "gradients": [{"history": [], "action": "look-a", "value": 0}]}' >"$tmp/typo.json"
"$apx" check-values "$m/two-sensors.json" "$m/two-sensors-policy.json" --horizon 3 --values "$tmp/typo.json" >/dev/null 2>"$tmp/err"
check "check-values: an unknown key (\"gradients\") is exit 2 listing the keys" "[ $? -eq 2 ] && grep -q 'unknown key \"gradients\"' $tmp/err && grep -q 'entropy, gradient, hessian' $tmp/err"
printf '{"entropy": 0.1654957511492530, "gradient": [{"history": [], "action": "look-a", "value": 0}, {"history": [], "action": "look-a", "value": 0}]}' >"$tmp/dup.json"
"$apx" check-values "$m/two-sensors.json" "$m/two-sensors-policy.json" --horizon 3 --values "$tmp/dup.json" >/dev/null 2>"$tmp/err"
check "check-values: a duplicated entry is exit 2 naming both places" "[ $? -eq 2 ] && grep -q 'again (first at /gradient/0)' $tmp/err"
"$apx" check-values "$m/two-sensors.json" "$m/two-sensors-policy.json" --horizon 3 --values "$tmp/vals.json" --require gradient,hessian >/dev/null 2>"$tmp/err"
check "check-values --require hessian: a missing part is exit 2" "[ $? -eq 2 ] && grep -q 'require hessian' $tmp/err"
printf '{"entropy": 0.1654957511492530, "gradient": [{"history": ["0"], "action": "look-a", "value": 0}]}' >"$tmp/noq.json"
"$apx" check-values "$m/two-sensors.json" "$m/two-sensors-policy.json" --horizon 3 --values "$tmp/noq.json" >/dev/null 2>"$tmp/err"
check "check-values: an entry naming no memory state says which exist" "[ $? -eq 2 ] && grep -q 'memory states (histories): \[\]' $tmp/err && grep -q 'actions: look-a, look-c' $tmp/err"
printf '{"entropy": 0.16549575114925300342429485983847627813780001, "gradient": [{"history": [], "action": "look-a", "value": -0.19798703032111537457098395441966837474940001}], "hessian": [{"row": {"history": [], "action": "look-a"}, "col": {"history": [], "action": "look-c"}, "value": 0.1}]}' >"$tmp/long.json"
"$apx" check-values "$m/two-sensors.json" "$m/two-sensors-policy.json" --horizon 3 --values "$tmp/long.json" >"$tmp/out" 2>&1
check "check-values: long values keep their columns apart, Hessian rows labelled by history and action" "python3 -c 'import sys; t=open(\"$tmp/out\").read().splitlines(); h=[l for l in t if l.startswith(\"quantity\")][0]; rows=[l for l in t if l.startswith(\"dH\") or l.startswith(\"d2H\") or l.startswith(\"H \")]; c=h.index(\"abs error\"); assert len(rows)==3, t; assert all(r[c-2:c]==\"  \" and r[c]!=\" \" for r in rows), t; assert any(\"d2H/dtheta [] look-a dtheta [] look-c\" in r for r in rows), t'"
"$apx" check-values "$m/two-sensors.json" "$m/two-sensors-policy.json" --horizon 3 --values "$tmp/badvals.json" >/dev/null 2>"$tmp/err"
check "check-values: a bad value names the file and path, exit 2" "[ $? -eq 2 ] && grep -q 'badvals.json: at /entropy' $tmp/err"
"$apx" sample "$m/memory2.json" "$m/memory2-logits.json" --horizon 3 --samples 500 --batches 40 >"$tmp/est.csv"
"$apx" sample "$m/memory2.json" "$m/memory2-logits.json" --horizon 3 --samples 500 --batches 40 --threads 2 >"$tmp/est2.csv"
check "sample: identical CSV for 1 and 2 threads" "cmp -s $tmp/est.csv $tmp/est2.csv"
"$apx" crosscheck "$m/memory2.json" "$m/memory2-logits.json" --horizon 3 --estimates "$tmp/est.csv" >"$tmp/out" 2>&1
check "crosscheck: apx's own unbiased estimates are consistent (exit 0)" "[ $? -eq 0 ] && grep -q '^CONSISTENT' $tmp/out"
awk -F, 'NR==1{print; next}{printf "%s,%s,%.17g,%s\n",$1,$2,$3+0.02,$4}' "$tmp/est.csv" >"$tmp/biased.csv"
"$apx" crosscheck "$m/memory2.json" "$m/memory2-logits.json" --horizon 3 --estimates "$tmp/biased.csv" >"$tmp/out" 2>&1
check "crosscheck: estimates biased by 0.02 are inconsistent (exit 1)" "[ $? -eq 1 ] && grep -q INCONSISTENT $tmp/out"
# Auto mode plans before the run: bounds mode when merged would exceed the budget.
g=$src/models/gridworld.json; fin=$src/../shared/data/published-final-policy.json
# Two budgets: the time (10 s, far below the projections, which vary between runs: T=8 merged with
# the gradient is projected at 30 to 180 s, bounds mode takes 2 to 3 s) and the work (9e4: merged
# mode at T=8 with the gradient holds over 2e5 classes, bounds mode 78480 beliefs at its largest
# step, a count that does not vary). Under a sanitizer (tools/sanitize.sh
# sets APX_TEST_SANITIZED=1) bounds mode is 8 times slower and merged mode, mostly GMP's
# uninstrumented code, hardly slower, so the time budget's margins do not hold: the work
# budget alone runs there.
budgets="time work"; [ "${APX_TEST_SANITIZED:-0}" = 1 ] && budgets=work
for budget in $budgets; do
  if [ $budget = time ]; then
    limits=(--max-seconds 10); over='merged enumeration at horizon 8 is projected to take'
  else
    limits=(--max-seconds 100000 --max-work 9e4); over='merged enumeration at horizon 8 is projected to need more than'
  fi
  timeout 300 "$apx" exact "$g" "$fin" -T 8 "${limits[@]}" >"$tmp/out" 2>"$tmp/err"
  check "auto mode: merged projected past the $budget budget runs bounds mode instead, saying so" \
    "[ $? -eq 0 ] && grep -q '$over' $tmp/err && grep -q 'running bounds mode' $tmp/err && grep -q '^run        bounds mode' $tmp/out"
  # (with the Hessian, merged mode's projection from its short probes ranges from 16 to 180 s:
  # the work budget alone decides, either in the plan or, when a loaded machine cuts the probes
  # short, when the merged run meets it; not under a sanitizer, where the probe stops at
  # horizon 4 and the merged run with its Hessian jets goes on for long before it does)
  if [ $budget = work ] && [ "${APX_TEST_SANITIZED:-0}" != 1 ]; then
    timeout 300 "$apx" exact "$g" "$fin" -T 8 "${limits[@]}" --hessian >"$tmp/out" 2>"$tmp/err"
    check "auto mode with --hessian over the $budget budget runs bounds mode too, with the Hessian" \
      "[ $? -eq 0 ] && grep -q 'running bounds mode instead (H, the gradient and the Hessian' $tmp/err && grep -q '^run        bounds mode' $tmp/out && grep -q '^Hessian' $tmp/out"
  fi
  timeout 300 "$apx" exact "$g" "$fin" -T 8 "${limits[@]}" --prune-mass 1e-12 >"$tmp/out" 2>"$tmp/err"
  check "auto mode with --prune-mass over the $budget budget: refused before any output, naming the horizon that fits and --mode bounds" \
    "[ $? -eq 3 ] && [ ! -s $tmp/out ] && grep -q 'horizon [0-9] fits' $tmp/err && grep -q 'drop --prune-mass and use --mode bounds' $tmp/err"
  timeout 300 "$apx" exact "$g" "$fin" -T 8 "${limits[@]}" --mode merged >"$tmp/out" 2>"$tmp/err"
  check "--mode merged over the $budget budget: refused by the probe, naming --mode bounds" \
    "[ $? -eq 3 ] && [ ! -s $tmp/out ] && grep -q -- '--mode bounds' $tmp/err"
done
# a merged run the plan let through (its probes are below the horizon) that meets a budget
# goes on in bounds mode: at T=7 the merged levels pass 10 MiB at depth 6
timeout 300 "$apx" exact "$g" "$fin" -T 7 --max-memory 0.01 >"$tmp/out" 2>"$tmp/err"
check "auto mode: a merged run over the memory budget at its full horizon goes on in bounds mode, saying so" \
  "[ $? -eq 0 ] && grep -q 'at horizon 7 holds .* over the memory budget.*running bounds mode instead' $tmp/err && grep -q -- '--mode bounds' $tmp/err && grep -q '^run        bounds mode' $tmp/out"
timeout 300 "$apx" exact "$g" "$fin" -T 7 --max-memory 0.01 --mode merged >"$tmp/out" 2>"$tmp/err"
check "--mode merged over the memory budget: exit 3, no output" "[ $? -eq 3 ] && [ ! -s $tmp/out ]"
timeout 120 "$apx" exact "$g" "$fin" -T 5 --prune-mass 1e-2 --no-gradient --json >"$tmp/out.json" 2>"$tmp/err"
check "--prune-mass with auto arithmetic: double intervals (pruning's width is not chased), digits follow the width" \
  "python3 -c 'import json; d=json.load(open(\"$tmp/out.json\")); assert d[\"precision_bits\"]==53, d[\"precision_bits\"]; assert len(d[\"entropy\"][\"lower\"])<25'"
timeout 120 "$apx" exact "$g" "$fin" -T 4 --prune-mass 1e-2 --no-gradient --arithmetic interval --precision 1024 --json >"$tmp/out.json" 2>"$tmp/err"
check "MPFI at 1024 bits with a wide (pruned) enclosure prints about 20 digits, not 300" \
  "python3 -c 'import json; d=json.load(open(\"$tmp/out.json\")); assert len(d[\"entropy\"][\"lower\"])<25 and len(d[\"entropy\"][\"upper\"])<25, d[\"entropy\"]'"
"$apx" exact "$g" "$fin" -T 6 --mode merged --arithmetic double --no-gradient --json >"$tmp/d.json" 2>/dev/null
"$apx" exact "$g" "$fin" -T 6 --mode merged --arithmetic interval --precision 53 --no-gradient --json >"$tmp/i.json" 2>/dev/null
check "double mode counts the same sequences as interval mode (merging keeps zero patterns apart)" \
  "python3 -c 'import json; a=json.load(open(\"$tmp/d.json\")); b=json.load(open(\"$tmp/i.json\")); assert a[\"sequences\"]==b[\"sequences\"]==1763815, (a[\"sequences\"], b[\"sequences\"])'"
timeout 120 "$apx" optimize "$g" -T 6 --table "$tmp/t.json" >"$tmp/out" 2>"$tmp/err"
check "optimize auto: exact beliefs projected past a minute at T=6, so the interval induction, saying so" \
  "[ $? -eq 0 ] && grep -q 'exact beliefs are projected to take' $tmp/err && grep -q 'certified interval' $tmp/out"
"$apx" optimize "$m/memory2.json" -T 3 --table "$tmp/t.json" >"$tmp/out" 2>"$tmp/err"
check "optimize auto on a small model: exact" "[ $? -eq 0 ] && grep -q 'exact beliefs' $tmp/out && [ ! -s $tmp/err ]"
timeout 120 "$apx" optimize "$g" -T 6 --arithmetic exact --max-seconds 2 --table "$tmp/t.json" >"$tmp/out" 2>"$tmp/err"
check "optimize --arithmetic exact projected past --max-seconds: refused naming --arithmetic interval" \
  "[ $? -eq 3 ] && grep -q -- '--arithmetic interval' $tmp/err"
# apx bench --derivatives: the brute-force peer's values are checked against apx's enclosures.
if /usr/bin/python3 -c 'import mpmath' 2>/dev/null || python3 -c 'import mpmath' 2>/dev/null; then
  (cd "$src" && "$apx" bench --derivatives --horizon-max 2 --jets-max 2 --peer-max 2) >"$tmp/out" 2>&1
  check "bench --derivatives: the mpmath peer agrees with apx's enclosures at T=2" "[ $? -eq 0 ] && grep -q 'agrees' $tmp/out"
  # a peer whose entropy is off by 1e-20 (far above apx's 1e-25 enclosure): found out, exit 1
  cat >"$tmp/bad_peer.py" <<PYPEER
import json, subprocess, sys
from fractions import Fraction
out = json.loads(subprocess.run([sys.executable, "$src/tools/peer_mpmath.py"] + sys.argv[1:], capture_output=True, text=True, check=True).stdout)
out["entropy"] = str(Fraction(out["entropy"]) + Fraction(1, 10**20))
print(json.dumps(out))
PYPEER
  (cd "$src" && "$apx" bench --derivatives --horizon-max 2 --jets-max 0 --peer-max 2 --peer "$tmp/bad_peer.py") >"$tmp/out" 2>&1
  check "bench --derivatives: a peer off by 1e-20 in H is reported as disagreeing (exit 1)" "[ $? -eq 1 ] && grep -q 'DISAGREES' $tmp/out"
fi
# tools/readme-check.sh itself: a true block passes (timings may differ), a false one fails.
printf '%s\n' '<!-- check: fast -->' '```console' '$ printf "took 1.25 s\nvalue 42\nA\nB\n"' 'took 9 s' 'value 42' '...' '```' >"$tmp/true.md"
sed 's/^value 42$/value 43/' "$tmp/true.md" >"$tmp/false.md"
printf 'took 3 s\nvalue 42\nC\n' >"$tmp/stored.txt"
printf '%s\n' "<!-- check: stored $tmp/stored.txt -->" '```console' 'took 1 s' 'value 42' '...' '```' >"$tmp/stored.md"
python3 "$src/tools/readme_check.py" "$tmp/true.md" >"$tmp/out" 2>&1
check "readme-check: a block that matches (timings aside, '...' eliding) passes" "[ $? -eq 0 ] && grep -q '1 checked, 0 failed' $tmp/out"
python3 "$src/tools/readme_check.py" "$tmp/false.md" >"$tmp/out" 2>&1
check "readme-check: a block whose number differs fails (exit 1)" "[ $? -eq 1 ] && grep -q '^FAIL' $tmp/out"
python3 "$src/tools/readme_check.py" "$tmp/stored.md" >"$tmp/out" 2>&1
check "readme-check: a block matching its stored output passes" "[ $? -eq 0 ] && grep -q 'matches' $tmp/out"
printf '%s\n' 'before' '<!-- check: fast -->' '```console' '$ printf "value 42\nA\n"' 'value 43' '' '```' 'after' >"$tmp/update.md"
python3 "$src/tools/readme_check.py" --update "$tmp/update.md" >/dev/null 2>&1
python3 "$src/tools/readme_check.py" "$tmp/update.md" >"$tmp/out" 2>&1
check "readme-check --update: a differing block is rewritten with the actual output, which then passes" "[ $? -eq 0 ] && grep -q '1 checked, 0 failed' $tmp/out && grep -qx 'value 42' $tmp/update.md && grep -qx A $tmp/update.md && grep -qx after $tmp/update.md && ! grep -q 'value 43' $tmp/update.md"
# A long run shows a progress bar with an ETA, and Ctrl-C stops it cleanly.
"$apx" exact "$m/memory2.json" "$m/memory2-policy.json" --horizon 9 --mode merged --hessian --progress always \
  --max-seconds 100000 --max-work 1e9 >/dev/null 2>"$tmp/err" &
pid=$!
sleep 3
kill -INT $pid
wait $pid
rc=$?
check "Ctrl-C: exit 130 with 'interrupted'" "[ $rc -eq 130 ] && grep -q 'apx: interrupted' $tmp/err"
check "progress bar with ETA after a second" "grep -q 'ETA' $tmp/err"
"$apx" --help >"$tmp/out" 2>&1
check "--help lists the commands" "[ $? -eq 0 ] && grep -q exact $tmp/out && grep -q prob $tmp/out"
"$apx" exact --help >"$tmp/out" 2>&1
check "exact --help" "[ $? -eq 0 ] && grep -q -- '--hessian' $tmp/out"
"$apx" gridworld >"$tmp/gw.json" 2>"$tmp/err"
check "gridworld writes the shipped paper instance" "[ $? -eq 0 ] && cmp -s $tmp/gw.json $m/gridworld.json && grep -q '32 states' $tmp/err"
"$apx" gridworld --starts "2,1:1" >/dev/null 2>"$tmp/err"
check "gridworld: a start on an obstacle is exit 2 naming the option" "[ $? -eq 2 ] && grep -q 'option --starts' $tmp/err"
"$apx" gridworld --rows 3 --cols 3 --obstacles "" --starts "0,0:1/2 2,0:1/2" --goals "2,2" --sensor "1,1 1,2" -o "$tmp/small.json" 2>/dev/null
printf '{"format": "apx-policy/1", "memory": 0, "parameterization": "logits", "rows": []}' >"$tmp/uniform.json"
"$apx" exact "$tmp/small.json" "$tmp/uniform.json" --horizon 2 --no-gradient >"$tmp/sum" 2>&1
check "gridworld variant loads and evaluates" "[ $? -eq 0 ] && grep -q '9 states, 2 observations, 1 actions' $tmp/sum"

"$apx" train "$m/two-sensors.json" --memory 1 --horizon 2 --samples 200 --iterations 20 --seed 3 -o "$tmp/trained.json" --log "$tmp/train.csv" --progress never 2>"$tmp/err"
check "train writes a logits policy and a 21-line CSV log" "[ $? -eq 0 ] && grep -q '\"parameterization\": \"logits\"' $tmp/trained.json && [ \$(wc -l <$tmp/train.csv) -eq 21 ] && head -1 $tmp/train.csv | grep -q '^iteration,entropy,se,gradient_norm,seconds$'"
"$apx" exact "$m/two-sensors.json" "$tmp/trained.json" --horizon 2 --no-gradient >/dev/null 2>&1
check "the trained policy loads and evaluates" "[ $? -eq 0 ]"
"$apx" train "$m/two-sensors.json" --memory 0 --horizon 2 --iterations 1 --init "$tmp/trained.json" -o "$tmp/t2.json" --log "$tmp/t2.csv" >/dev/null 2>"$tmp/err"
check "train --init with the wrong memory: exit 2 naming the fix" "[ $? -eq 2 ] && grep -q 'pass --memory 1' $tmp/err"

"$apx" optimize "$m/memory2.json" --horizon 2 --json --table "$tmp/table.json" --policy-out "$tmp/optpol.json" >"$tmp/opt.json" 2>"$tmp/err"
check "optimize --json has optimum, arithmetic, beliefs_per_step, seconds" "[ $? -eq 0 ] && python3 -c 'import json; d=json.load(open(\"$tmp/opt.json\")); assert all(k in d for k in (\"optimum\",\"arithmetic\",\"beliefs_per_step\",\"seconds\")); assert d[\"arithmetic\"]==\"exact\" and len(d[\"beliefs_per_step\"])==3; t=json.load(open(\"$tmp/table.json\")); assert t[\"format\"]==\"apx-optimal-policy/1\" and t[\"rows\"][0][\"history\"]==[]'"
"$apx" exact "$m/memory2.json" "$tmp/optpol.json" --horizon 2 --no-gradient --json >"$tmp/optval.json" 2>/dev/null
check "the optimal policy file evaluates to the optimum" "python3 -c 'import json; a=json.load(open(\"$tmp/opt.json\"))[\"optimum\"]; b=json.load(open(\"$tmp/optval.json\"))[\"entropy\"]; from fractions import Fraction as F; w=lambda e: F(e[\"upper\"])-F(e[\"lower\"]); assert F(a[\"lower\"]) <= F(b[\"upper\"]) and F(b[\"lower\"]) <= F(a[\"upper\"]), (a,b); assert w(a) < F(1,10**30) and w(b) < F(1,10**30), (a,b)'"
"$apx" optimize "$m/gridworld.json" --horizon 5 --arithmetic interval --json --table "" >"$tmp/opti.json" 2>"$tmp/err"
check "optimize --arithmetic interval: certified, narrow, overlapping the stored T=5 enclosure (figures/regen/optimum-T5.txt), beliefs for steps 0..T" "[ $? -eq 0 ] && python3 -c 'import json; d=json.load(open(\"$tmp/opti.json\")); assert d[\"arithmetic\"]==\"interval\" and d[\"certified\"]; from fractions import Fraction as F; lo=F(d[\"optimum\"][\"lower\"]); hi=F(d[\"optimum\"][\"upper\"]); t=open(\"$src/figures/regen/optimum-T5.txt\").read(); r=json.loads(t[t.index(\"{\"):t.rindex(\"}\")+1])[\"optimum\"]; assert lo <= hi < lo + F(1,10**12), d; assert lo <= F(r[\"upper\"]) and F(r[\"lower\"]) <= hi, (d, r); assert len(d[\"beliefs_per_step\"])==6 and d[\"last_step_evaluated\"] > 0'"
"$apx" gap "$m/two-sensors.json" --horizon-max 3 --policy "given=$m/two-sensors-policy.json" --random 2 --random-memory 1 --csv "$tmp/gap.csv" --plot "$tmp/gap" >"$tmp/gap.md" 2>"$tmp/err"
check "gap: a Markdown row per T, a CSV, PNG and SVG figures, optimum below every policy" "[ $? -eq 0 ] && [ \$(grep -c '^| [0-9]' $tmp/gap.md) -eq 3 ] && [ -s $tmp/gap.png ] && [ -s $tmp/gap.svg ] && python3 -c 'import csv; rows=list(csv.reader(open(\"$tmp/gap.csv\"))); assert len(rows)==4 and len(rows[0])==7; assert all(float(r[1]) <= float(r[4]) + 1e-12 and float(r[1]) <= float(r[6]) + 1e-12 for r in rows[1:])'"
"$apx" gap "$m/two-sensors.json" --policy "nolabel" >/dev/null 2>"$tmp/err"
check "gap: a --policy without LABEL= is exit 2 naming the fix" "[ $? -eq 2 ] && grep -q 'LABEL=FILE' $tmp/err"
"$apx" exact "$m/memory2.json" "$m/memory2-logits.json" --horizon 4 --mode bounds --json >"$tmp/b.json" 2>"$tmp/err"
"$apx" exact "$m/memory2.json" "$m/memory2-logits.json" --horizon 4 --arithmetic interval --json >"$tmp/bi.json" 2>/dev/null
check "exact --mode bounds: certified H and gradient overlapping the interval engine's" "[ $? -eq 0 ] && python3 -c 'import json; b=json.load(open(\"$tmp/b.json\")); r=json.load(open(\"$tmp/bi.json\")); assert b[\"arithmetic\"]==\"interval\"; ov=lambda x,y: float(x[\"lower\"]) <= float(y[\"upper\"]) and float(y[\"lower\"]) <= float(x[\"upper\"]); assert ov(b[\"entropy\"], r[\"entropy\"]); assert len(b[\"gradient\"])==len(r[\"gradient\"]) and all(ov(x,y) for x,y in zip(b[\"gradient\"], r[\"gradient\"]))'"
"$apx" exact "$m/memory2.json" "$m/memory2-logits.json" --horizon 3 --mode bounds --hessian --json >"$tmp/bh.json" 2>"$tmp/err"
"$apx" exact "$m/memory2.json" "$m/memory2-logits.json" --horizon 3 --arithmetic interval --hessian --json >"$tmp/bhi.json" 2>/dev/null
check "exact --mode bounds --hessian: a certified Hessian overlapping the interval engine's, narrower than 1e-12" "[ $? -eq 0 ] && python3 -c 'import json; b=json.load(open(\"$tmp/bh.json\")); r=json.load(open(\"$tmp/bhi.json\")); ov=lambda x,y: float(x[\"lower\"]) <= float(y[\"upper\"]) and float(y[\"lower\"]) <= float(x[\"upper\"]); assert b[\"mode\"]==\"bounds\" and len(b[\"hessian\"])==len(r[\"hessian\"])>0; assert all(ov(x,y) for x,y in zip(b[\"hessian\"], r[\"hessian\"])); assert all(float(x[\"upper\"])-float(x[\"lower\"]) < 1e-12 for x in b[\"hessian\"])'"
# A general POMDP (transition_by_action): every mode agrees, the optimum lies below, the sampler refuses.
for mode in tree merged bounds; do
  "$apx" exact "$m/tiger-reset.json" "$m/tiger-reset-policy.json" --horizon 4 --hessian --mode $mode --arithmetic interval --json >"$tmp/tr-$mode.json" 2>"$tmp/err"
done
check "a general POMDP: tree, merged and bounds mode give overlapping H, gradient and Hessian" "python3 -c 'import json; r=[json.load(open(\"$tmp/tr-%s.json\" % k)) for k in (\"tree\",\"merged\",\"bounds\")]; ov=lambda x,y: float(x[\"lower\"]) <= float(y[\"upper\"]) and float(y[\"lower\"]) <= float(x[\"upper\"]); assert all(ov(a[\"entropy\"], b[\"entropy\"]) for a in r for b in r); assert all(all(ov(x,y) for x,y in zip(a[k], b[k])) for k in (\"gradient\",\"hessian\") for a in r for b in r); assert 0 < float(r[0][\"entropy\"][\"lower\"]) < 1'"
"$apx" optimize "$m/tiger-reset.json" --horizon 4 --json --table "" >"$tmp/tr-opt.json" 2>"$tmp/err"
check "a general POMDP: the exact optimum lies below the policy's H" "[ $? -eq 0 ] && python3 -c 'import json; o=json.load(open(\"$tmp/tr-opt.json\"))[\"optimum\"]; h=json.load(open(\"$tmp/tr-tree.json\"))[\"entropy\"]; assert float(o[\"lower\"]) <= float(h[\"upper\"])'"
"$apx" prob "$m/tiger-reset.json" --actions listen,open-left,listen --observations hear-left,hear-left,hear-right >"$tmp/out" 2>&1
check "a general POMDP: apx prob moves the state by the action (listen, open, listen: 1/2 x 1/2 x 1/2 by hand)" "[ $? -eq 0 ] && grep -q 'P(o | a) = 1/8 (exact)' $tmp/out"
"$apx" sample "$m/tiger-reset.json" "$m/tiger-reset-policy.json" --horizon 4 -M 500 --batches 40 >"$tmp/tr-est.csv" 2>"$tmp/err"
"$apx" crosscheck "$m/tiger-reset.json" "$m/tiger-reset-policy.json" --horizon 4 --estimates "$tmp/tr-est.csv" >"$tmp/out" 2>&1
check "a general POMDP: the sampler's estimates are consistent with the exact H (crosscheck exit 0)" "[ $? -eq 0 ] && grep -q '^CONSISTENT' $tmp/out"
"$apx" exact "$m/memory2.json" "$m/memory2-logits.json" --horizon 4 --mode bounds --merge-bits 6 --json >"$tmp/b6.json" 2>"$tmp/err"
check "exact --mode bounds --merge-bits 6: a wider enclosure overlapping the fine one" "[ $? -eq 0 ] && python3 -c 'import json; b=json.load(open(\"$tmp/b6.json\")); r=json.load(open(\"$tmp/b.json\")); w=lambda x: float(x[\"upper\"])-float(x[\"lower\"]); assert float(b[\"entropy\"][\"lower\"]) <= float(r[\"entropy\"][\"upper\"]) and float(r[\"entropy\"][\"lower\"]) <= float(b[\"entropy\"][\"upper\"]); assert w(b[\"entropy\"]) >= w(r[\"entropy\"])'"
"$apx" exact "$m/memory2.json" "$m/memory2-logits.json" --horizon 2 --mode merged --merge-bits 6 >/dev/null 2>"$tmp/err"
check "exact --merge-bits without bounds mode is exit 2 naming the fix" "[ $? -eq 2 ] && grep -q 'add --mode bounds' $tmp/err"
"$apx" exact "$m/memory2.json" "$m/memory2-logits.json" --horizon 9 --mode bounds --max-work 10 >/dev/null 2>"$tmp/err"
check "exact --mode bounds over --max-work is exit 3 naming exact's own option" "[ $? -eq 3 ] && grep -q 'raise --max-work' $tmp/err && ! grep -q 'max-beliefs' $tmp/err"
"$apx" exact "$m/memory2.json" "$m/memory2-logits.json" --horizon 3 --hessian --mode tree --derivatives jets --json >"$tmp/jets.json" 2>/dev/null
"$apx" exact "$m/memory2.json" "$m/memory2-logits.json" --horizon 3 --hessian --mode tree --json >"$tmp/score.json" 2>/dev/null
check "exact: the score identity by default, labelled, and every entry overlaps --derivatives jets' enclosure" "python3 -c 'import json; from fractions import Fraction as F; a=json.load(open(\"$tmp/jets.json\")); b=json.load(open(\"$tmp/score.json\")); assert b[\"derivatives\"] == \"score\" and a[\"derivatives\"] == \"jets\"; ov=lambda x, y: F(x[\"lower\"]) <= F(y[\"upper\"]) and F(y[\"lower\"]) <= F(x[\"upper\"]); assert ov(a[\"entropy\"], b[\"entropy\"]); assert len(a[\"gradient\"]) == len(b[\"gradient\"]) and all(ov(x, y) for x, y in zip(a[\"gradient\"], b[\"gradient\"]))'"
"$apx" exact "$m/memory2.json" "$m/memory2-logits.json" --horizon 3 --json >"$tmp/auto.json" 2>/dev/null
check "exact, auto arithmetic: the precision follows from a first double-interval pass, is reported, and meets --width" "python3 -c 'import json; from fractions import Fraction as F; j=json.load(open(\"$tmp/auto.json\")); c=j[\"precision_choice\"]; assert 53 < j[\"precision_bits\"] < 128 and c[\"runs\"] == 1 and c[\"working_bits\"] >= j[\"precision_bits\"] and 1e-16 < c[\"first_pass_width\"] < 1e-12; assert F(j[\"entropy\"][\"upper\"]) - F(j[\"entropy\"][\"lower\"]) <= F(\"1e-25\")'"
"$apx" exact "$m/memory2.json" "$m/memory2-logits.json" --horizon 3 --precision 200 --json >"$tmp/p200.json" 2>/dev/null
check "exact, auto arithmetic with --precision: that precision, no first pass" "python3 -c 'import json; j=json.load(open(\"$tmp/p200.json\")); assert j[\"precision_bits\"] == 200 and \"precision_choice\" not in j'"
"$apx" exact "$m/memory2.json" "$m/memory2-logits.json" --horizon 3 --width 1e-40 --json >"$tmp/w40.json" 2>/dev/null
check "exact, auto arithmetic, --width 1e-40: more bits, still from the first pass, and the width is met" "python3 -c 'import json; from fractions import Fraction as F; j=json.load(open(\"$tmp/w40.json\")); a=json.load(open(\"$tmp/auto.json\")); assert j[\"precision_bits\"] > a[\"precision_bits\"] + 40; assert F(j[\"entropy\"][\"upper\"]) - F(j[\"entropy\"][\"lower\"]) <= F(\"1e-40\")'"
timeout 60 "$apx" exact "$m/memory2.json" "$m/memory2-logits.json" --horizon 2 --precision 53 --json >"$tmp/p53.json" 2>"$tmp/err"
check "exact --precision 53 with a width doubles cannot reach: ends (it looped forever), in double intervals, with a note" "[ $? -eq 0 ] && grep -q 'wider than --width' $tmp/err && python3 -c 'import json; assert json.load(open(\"$tmp/p53.json\"))[\"precision_bits\"] == 53'"
"$apx" optimize "$m/memory2.json" --horizon 4 --max-beliefs 50 >/dev/null 2>"$tmp/err"
check "optimize: too many beliefs is exit 3 with the horizon that fits" "[ $? -eq 3 ] && grep -q 'horizon 2 fits' $tmp/err"

python3 - "$m/memory2-logits.json" "$tmp" <<'PYCLI'
import json, sys
p = json.load(open(sys.argv[1]))
json.dump({"format": "apx-policy-trajectory/1", "memory": p["memory"], "parameterization": "logits",
           "iterations": [{"iteration": 0, "rows": p["rows"]}, {"iteration": 20, "rows": p["rows"]}]},
          open(sys.argv[2] + "/traj.json", "w"))
PYCLI
"$apx" exact "$m/memory2.json" "$m/memory2-logits.json" --horizon 3 --no-gradient --json 2>/dev/null >"$tmp/h.json"
hv=$(python3 -c "import json; print(json.load(open('$tmp/h.json'))['entropy']['lower'][:10])")
printf 'iteration,entropy\n1,%s\n21,%s\n' "$hv" "$hv" >"$tmp/curve-ok.csv"
printf 'iteration,entropy\n1,%s\n21,%s\n' "0.1" "0.1" >"$tmp/curve-bad.csv"
"$apx" crosscheck "$m/memory2.json" --horizon 3 --trajectory "$tmp/traj.json" --curve "$tmp/curve-ok.csv" --csv "$tmp/x.csv" >"$tmp/out" 2>&1
check "crosscheck --trajectory: exact values as the log are consistent (exit 0)" "[ $? -eq 0 ] && grep -q CONSISTENT $tmp/out && [ \$(wc -l <$tmp/x.csv) -eq 3 ]"
check "crosscheck --trajectory: the chi-square tails are probabilities summing to 1 (to their 4 printed digits), not NaN" "python3 -c 'import re,sys; t=open(\"$tmp/out\").read(); p=float(re.search(r\"P\\(larger\\) = ([^)]*)\\)\", t).group(1)); q=float(re.search(r\"P\\(smaller\\) = ([^ ]*) \", t).group(1)); assert 0 <= p <= 1 and 0 <= q <= 1 and abs(p + q - 1) < 1e-3, (p, q)'"
"$apx" crosscheck "$m/memory2.json" --horizon 3 --trajectory "$tmp/traj.json" --curve "$tmp/curve-bad.csv" --csv "$tmp/x.csv" --plot "$tmp/fig" >"$tmp/out" 2>&1
check "crosscheck --trajectory: a wrong log is inconsistent (exit 1), with a figure" "[ $? -eq 1 ] && grep -q INCONSISTENT $tmp/out && [ -s $tmp/fig.png ] && [ -s $tmp/fig.svg ]"
"$apx" crosscheck "$m/memory2.json" --horizon 3 --trajectory "$tmp/traj.json" --curve "$tmp/curve-ok.csv" --csv "$tmp/xc.csv" --certify-every 1 >"$tmp/out" 2>&1
check "crosscheck --trajectory --certify-every: certified columns (17-digit doubles) overlapping the exact enclosure, narrower than 1e-12" "[ $? -eq 0 ] && grep -q 'certified H for 2 policies' $tmp/out && python3 -c 'import csv; rows=list(csv.DictReader(open(\"$tmp/xc.csv\"))); assert len(rows)==2; import json; from fractions import Fraction as F; e=json.load(open(\"$tmp/h.json\"))[\"entropy\"]; lo=F(e[\"lower\"]); hi=F(e[\"upper\"]); ulp=F(1,2**52); assert all(F(r[\"certified_lower\"])*(1-ulp) <= hi and lo <= F(r[\"certified_upper\"])*(1+ulp) and F(r[\"certified_upper\"])-F(r[\"certified_lower\"]) < F(1,10**12) for r in rows), (rows, e)'"

python3 -c "import json; t=json.load(open('$tmp/traj.json')); del t['iterations'][1]['rows']; json.dump(t, open('$tmp/traj-bad.json','w'))"
rm -f "$tmp/xb.csv"
"$apx" crosscheck "$m/memory2.json" --horizon 3 --trajectory "$tmp/traj-bad.json" --curve "$tmp/curve-ok.csv" --csv "$tmp/xb.csv" >"$tmp/out" 2>&1
check "crosscheck --trajectory: a bad second entry is exit 2 naming its place, and leaves no partial table" "[ $? -eq 2 ] && grep -q 'traj-bad.json: at /iterations/1' $tmp/out && [ ! -e $tmp/xb.csv ] && [ ! -e $tmp/xb.csv.part ]"

python3 - "$m/memory2.json" "$tmp" <<'PYGEN'
import json, sys
m = json.load(open(sys.argv[1]))
m["initial"] = {s: "1/3" for s in m["initial"]}
json.dump(m, open(sys.argv[2] + "/memory2-uniform.json", "w"))
m["initial"] = {s: ("1/2" if i < 2 else "0") for i, s in enumerate(m["initial"])}
json.dump(m, open(sys.argv[2] + "/memory2-two-types.json", "w"))
PYGEN
"$apx" crosscheck "$m/memory2.json" --horizon 3 --trajectory "$tmp/traj.json" --curve "$tmp/curve-ok.csv" --csv "$tmp/xg.csv" --generator "$m/memory2.json" >"$tmp/out" 2>&1
"$apx" crosscheck "$m/memory2.json" --horizon 3 --trajectory "$tmp/traj.json" --curve "$tmp/curve-ok.csv" --csv "$tmp/x0.csv" >/dev/null 2>&1
check "crosscheck --generator MODEL itself: the same table as without a generator" "cmp -s $tmp/x0.csv $tmp/xg.csv"
check "crosscheck --generator: the output names the generator and iteration 0's z" "grep -q 'trajectories drawn from' $tmp/out && grep -q 'z of the first policy (iteration 0)' $tmp/out"
"$apx" crosscheck "$m/memory2.json" --horizon 3 --trajectory "$tmp/traj.json" --curve "$tmp/curve-ok.csv" --csv "$tmp/xu.csv" --samples 200000 --generator "$tmp/memory2-uniform.json" >"$tmp/out" 2>&1
check "crosscheck --generator with another prior moves apx's sampled column off the exact H" "python3 -c 'import csv; r=list(csv.DictReader(open(\"$tmp/xu.csv\"))); assert all(abs(float(x[\"apx_sampled\"]) - $hv) > 10 * float(x[\"apx_se\"]) for x in r), r'"
"$apx" crosscheck "$m/memory2.json" --horizon 3 --trajectory "$tmp/traj.json" --curve "$tmp/curve-ok.csv" --csv "$tmp/xu.csv" --generator "$tmp/memory2-uniform.json" --certify-every 1 >/dev/null 2>"$tmp/err"
check "crosscheck --generator with --certify-every is exit 2 naming the option" "[ $? -eq 2 ] && grep -q 'option --generator' $tmp/err"
"$apx" crosscheck "$m/memory2.json" --horizon 3 --trajectory "$tmp/traj.json" --curve "$tmp/curve-ok.csv" --csv "$tmp/xu.csv" --generator "$tmp/memory2-two-types.json" >/dev/null 2>"$tmp/err"
check "crosscheck --generator with another number of types is exit 2 naming the file" "[ $? -eq 2 ] && grep -q 'memory2-two-types.json' $tmp/err && grep -q 'initial states' $tmp/err"
"$apx" gridworld --softmax-q last-sweep -o "$tmp/gw-old.json" 2>/dev/null
check "gridworld --softmax-q last-sweep: another chain, labelled not the published rule" "[ $? -eq 0 ] && ! cmp -s $tmp/gw-old.json $m/gridworld.json && grep -q 'NOT the published' $tmp/gw-old.json && grep -q '\"softmax_q\": \"final-v\"' $m/gridworld.json"
"$apx" gridworld --uniform-start --robot-lag -o "$tmp/gw-ul.json" 2>/dev/null
check "gridworld --uniform-start --robot-lag: prior 1/3 on the three pair states (s0, s0)" "[ $? -eq 0 ] && python3 -c 'import json; m=json.load(open(\"$tmp/gw-ul.json\")); i=m[\"initial\"]; assert sorted(i.values())==[\"1/3\"]*3 and all(k.split(\"<-\")[0]==k.split(\"<-\")[1] for k in i), i'"
"$apx" gridworld --softmax-q last >/dev/null 2>"$tmp/err"
check "gridworld: an unknown --softmax-q is exit 2 listing the choices" "[ $? -ne 0 ] && grep -q 'final-v' $tmp/err"

"$apx" train "$m/two-sensors.json" --memory 1 --horizon 2 --samples 100 --iterations 5 -o "$tmp/tp.json" --log "$tmp/tp.csv" --plot "$tmp/conv" --compare "$tmp/tp.csv" --progress never >/dev/null 2>&1
check "train --plot writes PNG and SVG through gnuplot" "[ $? -eq 0 ] && [ -s $tmp/conv.png ] && [ -s $tmp/conv.svg ]"

(cd "$src" && "$apx" verify --claims X.1 --json --report "$tmp/x1.md" >"$tmp/x1.json" 2>/dev/null)
check "verify's report shows a refuted run's record (X.1 has no case/where/lhs/rhs)" "python3 -c 'import json; c=json.load(open(\"$tmp/x1.json\"))[\"claims\"][0]; r=open(\"$tmp/x1.md\").read(); assert c[\"verdict\"]==\"REFUTED\" and \"final_entropy_estimate\" in r, r'"
check "verify X.1: the paper's grid-world run is REFUTED, its estimate far below 0.22 - 10%" "python3 -c 'import json; c=json.load(open(\"$tmp/x1.json\"))[\"claims\"][0]; x=c[\"counterexample\"]; assert c[\"id\"]==\"X.1\" and c[\"arithmetic\"]==\"sampled\" and c[\"verdict\"]==\"REFUTED\" and \"apx run\" in c[\"evidence\"].replace(chr(39)+\"s\",\"\"), c; assert x[\"final_entropy_estimate\"] + 4 * x[\"standard_error\"] < 0.198, x'"

"$apx" beliefs "$m/memory2.json" "$m/memory2-logits.json" --horizon 3 --type 2 --samples 5 --csv "$tmp/bel.csv" --plot "$tmp/bel" >"$tmp/out" 2>&1
check "beliefs: a row per step whose posteriors sum to 1, and a figure" "[ $? -eq 0 ] && python3 -c 'import csv; r=list(csv.DictReader(open(\"$tmp/bel.csv\"))); assert len(r)==4; assert all(abs(sum(float(v) for k,v in x.items() if k!=\"step\")-1)<1e-9 for x in r)' && [ -s $tmp/bel.png ]"
"$apx" beliefs "$m/memory2.json" "$m/memory2-logits.json" --horizon 3 --type 9 >/dev/null 2>"$tmp/err"
check "beliefs: an unknown type is exit 2" "[ $? -eq 2 ] && grep -q 'option --type' $tmp/err"

"$apx" exact "$m/memory2.json" "$m/memory2-logits.json" --horizon 2 --posterior >"$tmp/out" 2>"$tmp/err"
check "exact --posterior with a logits policy: exit 2 naming the file, before printing anything" "[ $? -eq 2 ] && [ ! -s $tmp/out ] && grep -q 'memory2-logits.json: at /parameterization' $tmp/err"
"$apx" exact "$m/memory2.json" "$m/memory2-policy.json" --horizon 3 --posterior --max-rows 5 >"$tmp/out" 2>"$tmp/err"
check "exact --posterior over --max-rows: refused (exit 3) before printing anything" "[ $? -eq 3 ] && [ ! -s $tmp/out ] && grep -q 'max-rows' $tmp/err"
"$apx" exakt models/memory2.json >/dev/null 2>"$tmp/err"
check "a misspelled command is exit 2 naming it and the nearest command" "[ $? -eq 2 ] && grep -q 'unknown command \"exakt\"' $tmp/err && grep -q 'did you mean \"exact\"' $tmp/err"
(cd "$src" && "$apx" verify --claims P9 >/dev/null 2>"$tmp/err")
check "verify --claims with an unknown id lists the ids" "[ $? -eq 2 ] && grep -q 'unknown claim id \"P9\"' $tmp/err && grep -q 'the ids are .*P3.d.*X.2' $tmp/err"
(cd "$src" && "$apx" verify --claims P3.d --fail-on refuted >/dev/null 2>&1)
check "verify --fail-on refuted: exit 1 when a claim is refuted" "[ $? -eq 1 ]"
(cd "$src" && "$apx" verify --claims P2.a --fail-on refuted --report '' >/dev/null 2>&1)
check "verify --fail-on refuted: exit 0 when every claim holds" "[ $? -eq 0 ]"
"$apx" bench --dump "$tmp/new/dump" --case 0 >/dev/null 2>&1
check "bench --dump creates a missing folder and writes the case" "[ $? -eq 0 ] && [ -s $tmp/new/dump/bench-case0-model.json ] && [ -s $tmp/new/dump/bench-case0-policy.json ]"
"$apx" train "$m/two-sensors.json" --horizon 2 --iterations 1 --init uniform -o "$tmp/u.json" --log "$tmp/u.csv" >/dev/null 2>"$tmp/err"
check "train --init uniform (not a choice) is exit 2 listing the choices" "[ $? -eq 2 ] && grep -q 'choices are uniform01' $tmp/err && [ ! -e $tmp/u.json ]"

# apx import: the published files, the numbers, and bad input (exit 2, no partial file)
d=$src/../shared/data/pomdp
"$apx" import pomdp "$d/concert.POMDP" -o "$tmp/concert.json" >"$tmp/sum" 2>&1
check "import pomdp concert: exit 0, exact (largest change 0), and the model runs" "[ $? -eq 0 ] && grep -q 'largest change to a number (exact): 0' $tmp/sum && '$apx' exact $tmp/concert.json $m/concert-policy.json --horizon 3 >/dev/null 2>&1"
check "import pomdp concert: the file equals the embedded models/concert.json but for its description" "python3 -c 'import json; a=json.load(open(\"$tmp/concert.json\")); b=json.load(open(\"$m/concert.json\")); [x.pop(k, None) for x in (a, b) for k in (\"description\", \"metadata\")]; assert a == b'"
"$apx" import pomdp "$d/tiger.symbolic.pomdp" -o "$tmp/tiger.json" >/dev/null 2>"$tmp/err"
check "import pomdp tiger as published: exit 2 naming line 25, its exact sum and --rationalize, no file" "[ $? -eq 2 ] && grep -q 'line 25' $tmp/err && grep -q '50000000000000001/50000000000000000' $tmp/err && grep -q -- '--rationalize' $tmp/err && [ ! -e $tmp/tiger.json ] && [ ! -e $tmp/tiger.json.part ]"
"$apx" import pomdp "$d/tiger.symbolic.pomdp" --rationalize 1e-9 --json >"$tmp/tiger.json" 2>"$tmp/err"
check "import pomdp tiger --rationalize 1e-9 --json: the model on stdout, 0.15000000000000002 read as 3/20" "[ $? -eq 0 ] && python3 -c 'import json; d=json.load(open(\"$tmp/tiger.json\")); assert d[\"emission\"][\"tiger-left@listen\"][\"listen\"][\"tiger-right\"]==\"3/20\", d'"
"$apx" import pomdp "$d/1d.pomdp" --normalize -o "$tmp/1d.json" >"$tmp/sum" 2>&1
check "import pomdp 1d --normalize: prints the largest change" "[ $? -eq 0 ] && grep -q 'largest change to a number (exact): 1/3000000 (at line 14' $tmp/sum"
"$apx" import pomdp "$d/mini-hall2.pomdp" -o "$tmp/mh.json" >/dev/null 2>"$tmp/err"
check "import pomdp mini-hall2 (T: * : 12 without a row): exit 2 naming line 54" "[ $? -eq 2 ] && grep -q 'line 54' $tmp/err && [ \$(wc -l <$tmp/err) -eq 1 ] && [ ! -e $tmp/mh.json ]"
"$apx" import drn "$d/maze2_sl0.drn" --rationalize 1e-9 -o "$tmp/maze.json" >"$tmp/sum" 2>&1
check "import drn maze2 --rationalize 1e-9: exit 0, the init state spreads the start, missing actions noted" "[ $? -eq 0 ] && grep -q 'spreads the start' $tmp/sum && grep -q 'do not offer action .done.' $tmp/sum"
head -c 300 /dev/urandom >"$tmp/junk.pomdp"
"$apx" import pomdp "$tmp/junk.pomdp" -o "$tmp/junk.json" >/dev/null 2>"$tmp/err"
check "import pomdp of binary junk: exit 2, one line, no file" "[ $? -eq 2 ] && [ \$(wc -l <$tmp/err) -eq 1 ] && [ ! -e $tmp/junk.json ]"
# a short file declaring thousands of states: refused from its sizes (found by fuzzing: 2.4 GB before)
python3 -c "
import sys
print('states: 3579'); print('actions: 2'); print('observations: 9')" >"$tmp/wide.pomdp"
python3 -c "
print('@type: POMDP\n@parameters\n\n@reward_models\n\n@nr_states\n4000\n@nr_choices\n4000\n@model')
for i in range(4000): print('state %d {%d}%s\n\taction 0\n\t\t%d : 1' % (i, i % 3, ' init' if i == 0 else '', i))" >"$tmp/wide.drn"
for f in wide.pomdp wide.drn; do
  "$apx" import "${f#wide.}" "$tmp/$f" >/dev/null 2>"$tmp/err"
  check "import of $f with 1.6e7+ probabilities: refused (exit 2) before allocating" "[ $? -eq 2 ] && grep -q 'more than the importer holds' $tmp/err"
done
"$apx" import drn "$tmp/junk.pomdp" >/dev/null 2>"$tmp/err"
check "import drn of binary junk: exit 2" "[ $? -eq 2 ] && grep -q 'apx: error' $tmp/err"
"$apx" import pomdp "$d/concert.POMDP" --rationalize abc >/dev/null 2>"$tmp/err"
check "import --rationalize abc: exit 2 naming the option" "[ $? -eq 2 ] && grep -q -- '--rationalize' $tmp/err"

"$apx" export drn "$m/tiger.json" "$m/tiger-policy.json" --horizon 5 -o "$tmp/tiger.drn" >"$tmp/sum" 2>&1
check "export drn: a DTMC in exact fractions, written whole" "[ $? -eq 0 ] && grep -q '^@type: DTMC' $tmp/tiger.drn && grep -q '^@value_type: rational' $tmp/tiger.drn && grep -q ' : 17/20' $tmp/tiger.drn && grep -q 'exact fractions' $tmp/sum"
"$apx" export drn "$m/tiger.json" "$m/tiger-policy.json" --horizon 300 --max-states 500 -o "$tmp/big.drn" >/dev/null 2>"$tmp/err"
check "export drn past --max-states: refused (exit 3) naming the horizon that fits, no file" "[ $? -eq 3 ] && grep -q 'fits' $tmp/err && [ ! -e $tmp/big.drn ] && [ ! -e $tmp/big.drn.part ]"
"$apx" beliefs "$m/tiger.json" "$m/tiger-policy.json" --horizon 5 --type 1 --expected --csv "$tmp/b.csv" >"$tmp/sum" 2>&1
check "beliefs --expected on a general POMDP (tiger): exit 0 with a table" "[ $? -eq 0 ] && [ -s $tmp/b.csv ]"
exit $fail

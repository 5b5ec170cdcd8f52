#!/usr/bin/env bash
# CLI tests: verify and check-values. Usage: verify.sh APX SOURCE_DIR (ctest: cli-verify).
source "$(dirname "$0")/common.sh"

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
finish

#!/usr/bin/env bash
# CLI tests: bounds mode, general POMDPs, derivatives and auto precision. Usage: bounds.sh APX SOURCE_DIR (ctest: cli-bounds).
source "$(dirname "$0")/common.sh"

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
check "exact --mode bounds over --max-work bounds H from the levels that fit (exit 0), its note naming exact's own option and computation, not the optimum's" "[ $? -eq 0 ] && grep -q 'raise --max-work' $tmp/err && grep -q 'bounding H from the levels that fit' $tmp/err && ! grep -q 'max-beliefs' $tmp/err && grep -q \"bounds mode's enumeration at horizon 9 holds [0-9]* distinct beliefs at step\" $tmp/err && ! grep -q 'induction' $tmp/err"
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
# a long horizon whose steps a time projection once put past 1e15 s (it takes seconds): runs
timeout 300 "$apx" exact "$m/tiger.json" "$m/tiger-policy.json" --horizon 2047 --mode bounds --no-gradient --json >"$tmp/t2047.json" 2>"$tmp/err"
check "bounds mode at horizon 2047 on tiger: runs (no projection refuses it), certified and narrow" \
  "[ $? -eq 0 ] && python3 -c 'import json; d=json.load(open(\"$tmp/t2047.json\")); e=d[\"entropy\"]; assert d[\"mode\"]==\"bounds\" and 0 <= float(e[\"lower\"]) <= float(e[\"upper\"]) <= 1 and float(e[\"upper\"]) - float(e[\"lower\"]) < 1e-9, e'"
# Bounds at every horizon (docs/horizon.md): the infinite horizon, a closed-form limit (1/7 bits)
"$apx" exact "$m/reset-erasure.json" "$m/reset-erasure-policy.json" --horizon inf --gap 1e-8 --json >"$tmp/inf.json" 2>"$tmp/err"
check "exact --horizon inf: a certified interval around the closed-form limit 1/7, narrower than --gap, with how it was obtained" \
  "[ $? -eq 0 ] && python3 -c 'import json; d=json.load(open(\"$tmp/inf.json\")); e=d[\"entropy\"]; b=d[\"horizon_bounds\"]; assert d[\"horizon\"]==\"inf\" and d[\"mode\"]==\"bounds\" and b[\"exact\"] is False; assert float(e[\"lower\"]) <= 1/7 <= float(e[\"upper\"]) and b[\"gap\"] <= 1e-8; assert b[\"stopped_by\"]==\"gap\" and b[\"depth\"]==len(b[\"levels\"])-1 > 5; assert all(l[\"lower\"] <= 1/7 <= l[\"upper\"] for l in b[\"levels\"])'"
"$apx" exact "$m/reset-erasure.json" "$m/reset-erasure-policy.json" --horizon inf >"$tmp/inf.txt" 2>"$tmp/err"
check "exact --horizon inf: the table says the bounds are not exact, with the gap and the depth" \
  "[ $? -eq 0 ] && grep -q 'NOT EXACT: H bounded from levels 0\.\.' $tmp/inf.txt && grep -q 'H(S0 | Y_{0:inf}) in bits (bounds, not exact)' $tmp/inf.txt && grep -q 'gap ' $tmp/inf.txt"
"$apx" exact "$m/reset-erasure.json" "$m/reset-erasure-policy.json" --horizon infinite >/dev/null 2>"$tmp/err"
check "exact --horizon with a word that is not a horizon: exit 2 naming inf" "[ $? -eq 2 ] && grep -q 'or inf' $tmp/err"
"$apx" exact "$m/reset-erasure.json" "$m/reset-erasure-policy.json" --horizon inf --posterior >/dev/null 2>"$tmp/err"
check "exact --horizon inf --posterior: exit 2 (the sequences do not end)" "[ $? -eq 2 ] && grep -q 'finite --horizon' $tmp/err"
# past the budget at a finite horizon: bounds from the levels that fit, holding the tight value
"$apx" exact "$m/memory2.json" "$m/memory2-policy.json" --horizon 9 --mode bounds --no-gradient --json >"$tmp/h9.json" 2>/dev/null
"$apx" exact "$m/memory2.json" "$m/memory2-policy.json" --horizon 9 --mode bounds --no-gradient --max-work 20 --json >"$tmp/h9c.json" 2>"$tmp/err"
check "exact past --max-work: an interval around the tight value, from fewer levels, with a note" \
  "[ $? -eq 0 ] && grep -q 'bounding H from the levels that fit' $tmp/err && python3 -c 'import json; t=json.load(open(\"$tmp/h9.json\"))[\"entropy\"]; d=json.load(open(\"$tmp/h9c.json\")); c=d[\"entropy\"]; assert float(c[\"lower\"]) <= float(t[\"lower\"]) and float(t[\"upper\"]) <= float(c[\"upper\"]); assert d[\"horizon_bounds\"][\"stopped_by\"] in (\"budget\", \"horizon\")'"
finish

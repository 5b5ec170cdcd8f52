#!/usr/bin/env bash
# CLI tests: optimize (exact, interval, auto's choice), gap. Usage: optimize.sh APX SOURCE_DIR (ctest: cli-optimize).
source "$(dirname "$0")/common.sh"

timeout 120 "$apx" optimize "$g" -T 6 --table "$tmp/t.json" >"$tmp/out" 2>"$tmp/err"
check "optimize auto: exact beliefs projected past 100 MB at T=6 (from the probe's counts), so the interval induction, saying so" \
  "[ $? -eq 0 ] && grep -q 'the exact induction at horizon 6 is projected to build .* GB of rational beliefs' $tmp/err && grep -q 'running the interval induction instead' $tmp/err && grep -q 'certified interval' $tmp/out"
"$apx" optimize "$m/memory2.json" -T 3 --table "$tmp/t.json" >"$tmp/out" 2>"$tmp/err"
check "optimize auto on a small model: exact" "[ $? -eq 0 ] && grep -q 'exact beliefs' $tmp/out && [ ! -s $tmp/err ]"
timeout 120 "$apx" optimize "$g" -T 6 --arithmetic exact --max-beliefs 1000 --table "$tmp/t.json" >"$tmp/out" 2>"$tmp/err"
check "optimize --arithmetic exact projected past 100 MB: a note naming --arithmetic interval, then the live guard on the beliefs held (exit 3)" \
  "[ $? -eq 3 ] && grep -q 'note: the exact induction at horizon 6 is projected to build' $tmp/err && grep -q -- '--arithmetic interval is certified and far faster' $tmp/err && grep -q 'more than 1000 distinct beliefs at step [0-9]' $tmp/err"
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
"$apx" optimize "$m/memory2.json" --horizon 4 --max-beliefs 50 >/dev/null 2>"$tmp/err"
check "optimize: too many beliefs is exit 3 with the horizon that fits, in the optimum's words" "[ $? -eq 3 ] && grep -q 'horizon 2 fits' $tmp/err && grep -q 'backward induction at horizon [0-9]* holds more than 50 distinct beliefs' $tmp/err"
finish

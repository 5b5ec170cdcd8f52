#!/usr/bin/env bash
# CLI tests: verify X.1, beliefs, posterior, command names, bench --dump, an imported model's file horizon, export drn's labels, help texts. Usage: misc.sh APX SOURCE_DIR (ctest: cli-misc).
source "$(dirname "$0")/common.sh"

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

# An imported model's horizon in the file's steps, two apx steps each (tiger: a .pomdp file, act first,
# so --horizon 2T-1 is file horizon T; --horizon 2T ends on the act step of a_T, which adds nothing to H)
"$apx" exact "$m/tiger.json" "$m/tiger-policy.json" --horizon 3 --no-gradient --json >"$tmp/t3.json" 2>"$tmp/err"
"$apx" exact "$m/tiger.json" "$m/tiger-policy.json" --horizon 4 --no-gradient --json >"$tmp/t4.json" 2>>"$tmp/err"
"$apx" exact "$m/tiger.json" "$m/tiger-policy.json" --horizon 4 --no-gradient >"$tmp/t4.txt" 2>>"$tmp/err"
"$apx" exact "$m/memory2.json" "$m/memory2-policy.json" --horizon 2 --no-gradient --json >"$tmp/own.json" 2>>"$tmp/err"
check "exact on an imported model: the file horizon beside apx's (JSON and table); --horizon 4 of tiger is file horizon 2 and the action a_2, with file horizon 2's H" \
  "[ ! -s $tmp/err ] && python3 -c 'import json; from fractions import Fraction as F; a=json.load(open(\"$tmp/t3.json\")); b=json.load(open(\"$tmp/t4.json\")); own=json.load(open(\"$tmp/own.json\")); assert a[\"file_horizon\"][\"horizon\"]==2 and a[\"file_horizon\"][\"whole_file_steps\"], a; assert b[\"file_horizon\"][\"horizon\"]==2 and not b[\"file_horizon\"][\"whole_file_steps\"], b; assert F(b[\"entropy\"][\"lower\"]) <= F(a[\"entropy\"][\"upper\"]) and F(a[\"entropy\"][\"lower\"]) <= F(b[\"entropy\"][\"upper\"]); assert \"file_horizon\" not in own' && grep -q '^imported   file horizon 2 (observations z_1..z_2 after actions a_0..a_1; two apx steps per file step) and the action a_2 of file step 3: .*not a whole number of file steps.*file horizon 2.s (--horizon 3); file horizon 3 is --horizon 5' $tmp/t4.txt"
"$apx" optimize "$m/tiger.json" --horizon 4 --json --table "" >"$tmp/o4.json" 2>"$tmp/err"
"$apx" optimize "$m/tiger.json" --horizon 3 --table "" >"$tmp/o3.txt" 2>>"$tmp/err"
check "optimize on an imported model: the file horizon beside apx's (JSON and text)" \
  "[ ! -s $tmp/err ] && python3 -c 'import json; d=json.load(open(\"$tmp/o4.json\")); assert d[\"file_horizon\"][\"horizon\"]==2 and not d[\"file_horizon\"][\"whole_file_steps\"], d' && grep -q '^imported   file horizon 2 (observations z_1..z_2 after actions a_0..a_1; two apx steps per file step)$' $tmp/o3.txt"
"$apx" import drn "$d/maze2_sl0.drn" --rationalize 1e-9 -o "$tmp/maze.json" >/dev/null 2>&1
"$apx" optimize "$tmp/maze.json" --horizon 2 --json --table "" >"$tmp/m2.json" 2>"$tmp/err"
"$apx" optimize "$tmp/maze.json" --horizon 3 --table "" >"$tmp/m3.txt" 2>>"$tmp/err"
check "a DRN file observes s_0 first: --horizon 2T is file horizon T, --horizon 2T+1 adds the act step of a_T" \
  "[ ! -s $tmp/err ] && python3 -c 'import json; d=json.load(open(\"$tmp/m2.json\")); assert d[\"file_horizon\"][\"horizon\"]==1 and d[\"file_horizon\"][\"whole_file_steps\"], d' && grep -q '^imported   file horizon 1 (observations of s_0..s_1, action a_0; two apx steps per file step) and the action a_1 of file step 2: .*(--horizon 2); file horizon 2 is --horizon 4' $tmp/m3.txt"
"$apx" export drn "$m/tiger.json" "$m/tiger-policy.json" --horizon 4 -o "$tmp/t4.drn" >"$tmp/sum" 2>&1
check "export drn of an imported model: its summary names the file horizon" "[ $? -eq 0 ] && grep -q 'horizon 4 (imported model: file horizon 2 (observations z_1..z_2 after actions a_0..a_1; two apx steps per file step) and the action a_2 of file step 3' $tmp/sum"
# the commands whose standard output is a CSV or a fixed table say it on standard error
"$apx" sample "$m/tiger.json" "$m/tiger-policy.json" --horizon 3 -M 20 --batches 1 >"$tmp/s.csv" 2>"$tmp/s.err"
"$apx" sample "$m/memory2.json" "$m/memory2-policy.json" --horizon 3 -M 20 --batches 1 >/dev/null 2>"$tmp/s2.err"
"$apx" beliefs "$m/tiger.json" "$m/tiger-policy.json" --horizon 3 --type 1 --samples 2 --csv "$tmp/tb.csv" >/dev/null 2>"$tmp/b.err"
check "sample and beliefs on an imported model: a note names the file horizon on stderr, CSV unchanged; none for apx's own timing" \
  "grep -q '^note: imported model: file horizon 2 (observations z_1..z_2 after actions a_0..a_1; two apx steps per file step)$' $tmp/s.err && grep -q '^note: imported model: file horizon 2 ' $tmp/b.err && ! grep -q 'imported' $tmp/s2.err && ! grep -q 'imported' $tmp/s.csv"

# export drn's labels keep letters, digits and '_': names that would share one are refused
sed 's/"tiger-right"/"tiger_left"/g' "$m/tiger.json" >"$tmp/clash.json"
sed 's/"tiger-right"/"tiger_left"/g' "$m/tiger-policy.json" >"$tmp/clash-policy.json"
"$apx" export drn "$tmp/clash.json" "$tmp/clash-policy.json" --horizon 1 -o "$tmp/clash.drn" >/dev/null 2>"$tmp/err"
check "export drn: observations tiger-left and tiger_left, one label word: exit 2 naming both and the fix, no file" \
  "[ $? -eq 2 ] && grep -q 'observations \"tiger-left\" and \"tiger_left\" both give the DRN label word tiger_left' $tmp/err && grep -q 'rename one' $tmp/err && [ ! -e $tmp/clash.drn ]"
"$apx" export drn --help >"$tmp/out" 2>&1
check "export drn --help says how a name becomes a label" "[ $? -eq 0 ] && tr -s ' \n' ' ' <$tmp/out | grep -q 'tiger-left is obs_0_tiger_left'"
"$apx" exact --help >"$tmp/out" 2>&1
check "exact --help says that Y holds the actions as well as the observations" "[ $? -eq 0 ] && tr -s ' \n' ' ' <$tmp/out | grep -q 'Y holds the actions as well as the observations'"

finish

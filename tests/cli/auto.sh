#!/usr/bin/env bash
# CLI tests: auto mode's plan on the grid world: tree, merged or bounds, from counts. Usage: auto.sh APX SOURCE_DIR (ctest: cli-auto).
source "$(dirname "$0")/common.sh"

# Auto mode plans before the run, from counts: bounds mode when merged is projected past a
# budget. The work budget 9e4: merged mode at T=8 with the gradient builds 3.5e6 classes (the
# plan projects them within 3% from its probes up to horizon 5), bounds mode holds 78480 beliefs
# at its largest step. Counts do not vary with the machine, its load or a sanitizer.
limits=(--max-work 9e4)
timeout 300 "$apx" exact "$g" "$fin" -T 8 "${limits[@]}" >"$tmp/out" 2>"$tmp/err"
check "auto mode: merged projected past the work budget runs bounds mode instead, saying so" \
  "[ $? -eq 0 ] && grep -q 'merged enumeration at horizon 8 is projected to build [0-9]* classes' $tmp/err && grep -q 'over --max-work 90000; running bounds mode' $tmp/err && grep -q '^run        bounds mode' $tmp/out"
timeout 300 "$apx" exact "$g" "$fin" -T 8 "${limits[@]}" --hessian >"$tmp/out" 2>"$tmp/err"
check "auto mode with --hessian over the work budget runs bounds mode too, with the Hessian" \
  "[ $? -eq 0 ] && grep -q 'running bounds mode instead (H, the gradient and the Hessian' $tmp/err && grep -q '^run        bounds mode' $tmp/out && grep -q '^Hessian' $tmp/out"
timeout 300 "$apx" exact "$g" "$fin" -T 8 "${limits[@]}" --prune-mass 1e-12 >"$tmp/out" 2>"$tmp/err"
check "auto mode with --prune-mass over the work budget: runs under the live guard, which refuses (exit 3) before any output, naming the depth that fits and --mode bounds" \
  "[ $? -eq 3 ] && [ ! -s $tmp/out ] && grep -q 'running it under the live guards, since --prune-mass needs it' $tmp/err && grep -q 'built more than 90000 classes' $tmp/err && grep -q 'a horizon below [0-9] fits' $tmp/err && grep -q -- '--mode bounds' $tmp/err"
timeout 300 "$apx" exact "$g" "$fin" -T 8 "${limits[@]}" --mode merged >"$tmp/out" 2>"$tmp/err"
check "--mode merged over the work budget: refused (exit 3) by the classes built, naming --mode bounds" \
  "[ $? -eq 3 ] && [ ! -s $tmp/out ] && grep -q 'built more than 90000 classes' $tmp/err && grep -q -- '--mode bounds' $tmp/err"
# The same plan and notes whatever the threads and the load: two runs, one beside a CPU hog
# and on one thread, print the same stderr but for the time estimate ("about N s").
"$apx" exact "$g" "$fin" -T 6 --max-work 3e4 --no-gradient --json >"$tmp/p1.json" 2>"$tmp/p1.err"
( end=$((SECONDS + 60)); while [ $SECONDS -lt $end ]; do :; done ) & hog=$!
"$apx" exact "$g" "$fin" -T 6 --max-work 3e4 --no-gradient --json --threads 1 >"$tmp/p2.json" 2>"$tmp/p2.err"
kill $hog 2>/dev/null; wait $hog 2>/dev/null
strip() { sed -E 's/(about )?[0-9.e+]+ s( \(about [^)]*\))? on this machine/T on this machine/' "$1"; }
check "the plan's notes are the same beside a CPU hog and on one thread (the time estimate aside)" \
  "[ -s $tmp/p1.err ] && [ \"\$(strip $tmp/p1.err)\" = \"\$(strip $tmp/p2.err)\" ]"
check "the plan's counts and the result are the same beside a CPU hog and on one thread" \
  "python3 -c 'import json; a, b = (json.load(open(\"$tmp/p%d.json\" % i)) for i in (1, 2)); [x[\"plan\"].pop(\"estimated_seconds\") for x in (a, b)]; assert a[\"plan\"] == b[\"plan\"] and a[\"entropy\"] == b[\"entropy\"] and a[\"mode\"] == b[\"mode\"] == \"bounds\", (a[\"plan\"], b[\"plan\"])'"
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
finish

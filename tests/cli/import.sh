#!/usr/bin/env bash
# CLI tests: import and export of published files. Usage: import.sh APX SOURCE_DIR (ctest: cli-import).
source "$(dirname "$0")/common.sh"

# apx import: the published files, the numbers, and bad input (exit 2, no partial file)
"$apx" import pomdp "$d/concert.POMDP" -o "$tmp/concert.json" >"$tmp/sum" 2>&1
check "import pomdp concert: exit 0, exact (largest change 0), and the model runs" "[ $? -eq 0 ] && grep -q 'largest change to a number, from the file.s exact decimal: 0 exactly' $tmp/sum && '$apx' exact $tmp/concert.json $m/concert-policy.json --horizon 3 >/dev/null 2>&1"
check "import pomdp concert: the file equals the embedded models/concert.json but for its description" "python3 -c 'import json; a=json.load(open(\"$tmp/concert.json\")); b=json.load(open(\"$m/concert.json\")); [x.pop(k, None) for x in (a, b) for k in (\"description\", \"metadata\")]; assert a == b'"
"$apx" import pomdp "$d/tiger.symbolic.pomdp" -o "$tmp/tiger.json" >/dev/null 2>"$tmp/err"
check "import pomdp tiger as published: exit 2 naming line 25, its exact sum and --rationalize, no file" "[ $? -eq 2 ] && grep -q 'line 25' $tmp/err && grep -q '50000000000000001/50000000000000000' $tmp/err && grep -q -- '--rationalize' $tmp/err && [ ! -e $tmp/tiger.json ] && [ ! -e $tmp/tiger.json.part ]"
"$apx" import pomdp "$d/tiger.symbolic.pomdp" --rationalize 1e-9 --json >"$tmp/tiger.json" 2>"$tmp/err"
check "import pomdp tiger --rationalize 1e-9 --json: the model on stdout, 0.15000000000000002 read as 3/20" "[ $? -eq 0 ] && python3 -c 'import json; d=json.load(open(\"$tmp/tiger.json\")); assert d[\"emission\"][\"tiger-left@listen\"][\"listen\"][\"tiger-right\"]==\"3/20\", d'"
"$apx" import pomdp "$d/1d.pomdp" --normalize -o "$tmp/1d.json" >"$tmp/sum" 2>&1
check "import pomdp 1d --normalize: prints the largest change, exactly and in decimal" "[ $? -eq 0 ] && grep -q 'largest change to a number, from the file.s exact decimal: 1/3000000 exactly, about 3.33e-7 (3 digits, rounded) (at line 14' $tmp/sum"
"$apx" import pomdp "$d/1d.pomdp" --rationalize 1e-9 -o "$tmp/1d.json" >/dev/null 2>"$tmp/err"
check "import pomdp 1d --rationalize 1e-9 (too small): exit 2, the fix names --rationalize 1e-6, not the tolerance given" "[ $? -eq 2 ] && grep -q 'fix: pass --rationalize 1e-6,' $tmp/err && ! grep -q 'pass --rationalize 1e-9' $tmp/err && grep -q -- '--rationalize 1e-9 is less than that' $tmp/err"
"$apx" import pomdp "$d/hallway.POMDP" --rationalize 1e-6 -o "$tmp/hall.json" >"$tmp/sum" 2>&1
check "import pomdp hallway --rationalize 1e-6: rows that summed to 1 still do (a remainder placed, said), the change in decimal" "[ $? -eq 0 ] && grep -q 'the simplest fractions did not sum to 1' $tmp/sum && grep -q 'largest change to a number, from the file.s exact decimal: (an exact fraction of [0-9]* characters), about [0-9.]*e-[0-9]* (3 digits, rounded)' $tmp/sum"
printf 'values: rewards\nstates: 1\nactions: 1\nobservations: 1\nT: 0 identity\nO: 0 uniform\n' >"$tmp/rewards.pomdp"
"$apx" import pomdp "$tmp/rewards.pomdp" -o "$tmp/rewards.json" >"$tmp/sum" 2>&1
check "import pomdp with values: rewards: exit 0, read and ignored with a note" "[ $? -eq 0 ] && grep -q 'note: values: rewards read and ignored' $tmp/sum"
sed 's/^\t\t2 : 1$/\t\t2 : [0.1, 0.2]/' "$d/maze2_sl0.drn" >"$tmp/interval.drn"
"$apx" import drn "$tmp/interval.drn" -o "$tmp/interval.json" >/dev/null 2>"$tmp/err"
check "import drn with an interval probability: exit 2 naming the line, the token and that intervals are not supported" "[ $? -eq 2 ] && grep -q 'interval.drn: at line [0-9]*, column 7: the transition probability .\[0.1, 0.2\]. is an interval: interval models are not supported' $tmp/err"
# every published file imports as published, or its refusal names the line and an option with
# which it imports (mini-hall2 alone is malformed: no option helps, the error names line 54)
for f in "$d"/*.pomdp "$d"/*.POMDP "$d"/*.drn; do
  kind=pomdp other=drn; case "$f" in *.drn) kind=drn other=pomdp;; esac
  name=$(basename "$f")
  "$apx" import $other "$f" -o "$tmp/p.json" >/dev/null 2>"$tmp/err"
  check "import $other $name (the other format): exit 2 naming a line and apx import $kind, no file" "[ $? -eq 2 ] && grep -q ': at line [0-9]*' $tmp/err && grep -q '(apx import $kind)' $tmp/err && [ ! -e $tmp/p.json ]"
  "$apx" import $kind "$f" -o "$tmp/p.json" >/dev/null 2>"$tmp/err"
  rc=$?
  opt=$(grep -o '(fix: pass --rationalize [0-9e.-]*\|(fix: pass --normalize' "$tmp/err" | sed 's/(fix: pass //')
  if [ "$name" = mini-hall2.pomdp ]; then
    for o in "" "--normalize" "--rationalize 1e-4"; do
      "$apx" import $kind "$f" $o -o "$tmp/p.json" >/dev/null 2>"$tmp/err"
      check "import $kind $name $o: exit 2 naming line 54 (T: * : 12 has no row), no file" "[ $? -eq 2 ] && grep -q 'line 54, column 1: the T: row expects 13 probabilities' $tmp/err && [ ! -e $tmp/p.json ]"
    done
  elif [ $rc -eq 0 ]; then
    check "import $kind $name: imports as published" "true"
  else
    check "import $kind $name: refused (exit 2) naming a line and an option" "[ $rc -eq 2 ] && grep -q ': at line [0-9]*' $tmp/err && [ -n '$opt' ]"
    "$apx" import $kind "$f" $opt -o "$tmp/p.json" >/dev/null 2>&1
    check "import $kind $name $opt (the option its refusal names): imports" "[ $? -eq 0 ] && [ -s $tmp/p.json ]"
  fi
  rm -f "$tmp/p.json"
done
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
finish

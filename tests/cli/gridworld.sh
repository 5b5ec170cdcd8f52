#!/usr/bin/env bash
# CLI tests: help, gridworld and train. Usage: gridworld.sh APX SOURCE_DIR (ctest: cli-gridworld).
source "$(dirname "$0")/common.sh"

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
"$apx" gridworld --softmax-q last-sweep -o "$tmp/gw-old.json" 2>/dev/null
check "gridworld --softmax-q last-sweep: another chain, labelled not the published rule" "[ $? -eq 0 ] && ! cmp -s $tmp/gw-old.json $m/gridworld.json && grep -q 'NOT the published' $tmp/gw-old.json && grep -q '\"softmax_q\": \"final-v\"' $m/gridworld.json"
"$apx" gridworld --uniform-start --robot-lag -o "$tmp/gw-ul.json" 2>/dev/null
check "gridworld --uniform-start --robot-lag: prior 1/3 on the three pair states (s0, s0)" "[ $? -eq 0 ] && python3 -c 'import json; m=json.load(open(\"$tmp/gw-ul.json\")); i=m[\"initial\"]; assert sorted(i.values())==[\"1/3\"]*3 and all(k.split(\"<-\")[0]==k.split(\"<-\")[1] for k in i), i'"
"$apx" gridworld --softmax-q last >/dev/null 2>"$tmp/err"
check "gridworld: an unknown --softmax-q is exit 2 listing the choices" "[ $? -ne 0 ] && grep -q 'final-v' $tmp/err"

"$apx" train "$m/two-sensors.json" --memory 1 --horizon 2 --samples 100 --iterations 5 -o "$tmp/tp.json" --log "$tmp/tp.csv" --plot "$tmp/conv" --compare "$tmp/tp.csv" --progress never >/dev/null 2>&1
check "train --plot writes PNG and SVG through gnuplot" "[ $? -eq 0 ] && [ -s $tmp/conv.png ] && [ -s $tmp/conv.svg ]"
"$apx" bench --dump "$tmp/new/dump" --case 0 >/dev/null 2>&1
check "bench --dump creates a missing folder and writes the case" "[ $? -eq 0 ] && [ -s $tmp/new/dump/bench-case0-model.json ] && [ -s $tmp/new/dump/bench-case0-policy.json ]"
"$apx" train "$m/two-sensors.json" --horizon 2 --iterations 1 --init uniform -o "$tmp/u.json" --log "$tmp/u.csv" >/dev/null 2>"$tmp/err"
check "train --init uniform (not a choice) is exit 2 listing the choices" "[ $? -eq 2 ] && grep -q 'choices are uniform01' $tmp/err && [ ! -e $tmp/u.json ]"
finish

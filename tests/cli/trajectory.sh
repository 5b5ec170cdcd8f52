#!/usr/bin/env bash
# CLI tests: crosscheck --trajectory and --generator. Usage: trajectory.sh APX SOURCE_DIR (ctest: cli-trajectory).
source "$(dirname "$0")/common.sh"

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
finish

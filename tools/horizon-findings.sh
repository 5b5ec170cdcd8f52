#!/usr/bin/env bash
# The findings table of docs/horizon.md: certified bounds at long and infinite horizons for the
# embedded models, the grid world under the published policies, and every POMDP file of
# ../shared/data/pomdp/ that imports (a uniform memory-0 policy). Each row: [lower, upper], the
# gap, depth, unexpanded mass, why it stopped, seconds and peak memory, and the command.
# Usage: bash tools/horizon-findings.sh [OUT.md] [PARTS]   (all parts: about 40 minutes on a
# 2-core machine); PARTS: any of "embedded grid pomdp" (default all three).
set -euo pipefail
cd "$(dirname "$0")/.."
apx=${APX:-./build/apx}
out=${1:-figures/regen/horizon-findings.md}
parts=${2:-embedded grid pomdp}
want() { [[ " $parts " == *" $1 "* ]]; }
shared=../shared/data
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

uniform() {  # a uniform memory-0 policy for the model $1, into $2
  python3 - "$1" "$2" <<'EOF'
import json, sys
m = json.load(open(sys.argv[1]))
A = m["actions"]
json.dump({"format": "apx-policy/1", "memory": 0, "parameterization": "probabilities",
           "rows": [{"history": [], "values": {a: "1/%d" % len(A) for a in A}}]}, open(sys.argv[2], "w"))
EOF
}

rows=()
run() {  # label, model, policy, horizon, extra options...
  local label=$1 model=$2 policy=$3 horizon=$4
  shift 4
  local cmd="apx exact $model $policy --horizon $horizon --no-gradient --json $*"
  cmd=${cmd//$work\//}  # an imported file by its name (its import command is in the label)
  local t0 t1 json peak
  /usr/bin/time -f "%e %M" -o "$work/time" "$apx" exact "$model" "$policy" --horizon "$horizon" --no-gradient --json --progress never "$@" \
    >"$work/out.json" 2>"$work/err" || { rows+=("| $label | $horizon | refused: $(tail -1 "$work/err" | cut -c1-120) | | | | | | \`$cmd\` |"); return 0; }
  read -r secs peak <"$work/time"
  rows+=("$(python3 - "$work/out.json" "$label" "$horizon" "$secs" "$peak" "$cmd" <<'EOF'
import json, sys
j = json.load(open(sys.argv[1]))
label, horizon, secs, peak, cmd = sys.argv[2:]
lo, hi = float(j["entropy"]["lower"]), float(j["entropy"]["upper"])
b = j.get("horizon_bounds")
if b is None:
    how, depth, cut, stop = "computed (%s mode)" % j["mode"], horizon, "0", "-"
else:
    how, depth, cut, stop = "bounds", str(b["depth"]), "%.3g" % b["cut_mass"], b["stopped_by"]
print("| %s | %s | [%.6f, %.6f] | %.2g | %s | %s | %s | %s s, %d MiB | `%s` |"
      % (label, horizon, lo, hi, hi - lo, depth, cut, stop, secs, int(peak) // 1024, cmd))
EOF
)")
}

m=models
want embedded && for name in binary-symmetric erasure reset-erasure prop1 two-sensors memory2 concert tiger tiger-reset; do
  policy=$m/$name-policy.json
  [ "$name" = tiger-reset ] && policy=$m/tiger-reset-policy.json
  run "$name" "$m/$name.json" "$policy" inf --gap 1e-6
done
want grid && for p in initial final; do
  for T in 10 20 50 inf; do
    # T = 10 fits the default budget (computed); past it, a budget that keeps a row near a minute
    budget=(--max-work 2e5)
    [ "$T" = 10 ] && budget=()
    run "grid world, published $p policy" $m/gridworld.json $shared/published-$p-policy.json $T --gap 1e-3 "${budget[@]}"
  done
done
want pomdp || files=()
declare -A import_opts=([tiger.symbolic.pomdp]="--rationalize 1e-9" [1d.pomdp]="--rationalize 1e-6" [4x4.95.POMDP]="--normalize")
want pomdp && files=("$shared"/pomdp/*.pomdp "$shared"/pomdp/*.POMDP "$shared"/pomdp/*.drn)
for f in "${files[@]}"; do
  base=$(basename "$f")
  kind=pomdp
  [ "${base##*.}" = drn ] && kind=drn
  opts=${import_opts[$base]:-}
  [ "$kind" = drn ] && opts="--rationalize 1e-9"
  # shellcheck disable=SC2086
  if ! "$apx" import $kind "$f" $opts -o "$work/$base.json" 2>"$work/err"; then
    rows+=("| $base | inf | does not import: $(grep -m1 error "$work/err" | cut -c1-140) | | | | | | \`apx import $kind $base $opts\` |")
    continue
  fi
  uniform "$work/$base.json" "$work/$base-uniform.json"
  run "$base (uniform, memory 0; import $opts)" "$work/$base.json" "$work/$base-uniform.json" inf --gap 1e-4 --max-work 1e4
done

{
  echo "| model | T | H (bits) | gap | depth | unexpanded mass | stopped by | time, memory | command |"
  echo "|---|---|---|---|---|---|---|---|---|"
  printf '%s\n' "${rows[@]}"
} >"$out"
echo "wrote $out"

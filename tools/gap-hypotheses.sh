#!/bin/bash
# Which process did the published run sample, and which model did its estimator filter with?
# `apx crosscheck --trajectory` compares the run's logged entropies with apx's sampled estimate of
# the same policies, trajectories drawn from a generator (--generator) and posteriors from the
# estimator's model, as the published estimator computes them.
#
# Table 1: every combination of {start from the prior, uniform start (the published sampler's
# choice(env.initial_states))} x {no lag, the robot's action drawn at s_{t-1} (the published
# sampler's order)} x {the estimator's priors as gridworld.md pairs them, exchanged (the paper's
# text)}, on the published code's chain, SAMPLES trajectories per policy (default 10^6).
# Then, for the best-fitting hypotheses, the Neyman-Pearson log-likelihood-ratio test between
# each pair (the most powerful test between two simple hypotheses), with its expected size.
# Table 2: other variants of the model (prior pairings, layout, temperature, slip, detection,
# horizon), generator = model, VARIANT_SAMPLES per policy (default 20000).
# Table 1's per-policy CSVs (apx crosscheck's columns) are kept in OUT (default
# figures/gap-hypotheses), with a figure of the two best hypotheses' z per iteration
# (OUT.png, OUT.svg).
# Usage: tools/gap-hypotheses.sh [APX] [SHARED] [SAMPLES] [VARIANT_SAMPLES] [THREADS] [OUT]
set -u
apx=${1:-build/apx}
shared=${2:-../shared}
samples=${3:-1000000}
variant_samples=${4:-20000}
threads=${5:-2}
out=${6:-figures/gap-hypotheses}
mkdir -p "$out"
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
traj=$shared/data/published-policy-trajectory.json
curve=$shared/data/published-entropy-curve.csv

# crosscheck NAME MODEL GENERATOR HORIZON SAMPLES: the run's table in $work/NAME.csv, its output in $work/NAME.out
crosscheck() {
  local gen=()
  [ "$3" != "-" ] && gen=(--generator "$3")
  "$apx" crosscheck "$2" --horizon "$4" --samples "$5" --threads "$threads" --trajectory "$traj" --curve "$curve" \
    "${gen[@]}" --csv "$work/$1.csv" >"$work/$1.out" 2>&1
}
# the row's numbers from crosscheck's summary lines, and the log's scatter against the spread
# the hypothesis predicts: from iteration 200 on, where the policy changes slowly, the
# residuals r_k = log_k - apx_k of successive logged policies have var(r_{k+1} - r_k) = 2 s^2
# whatever slowly varying offset they share, so sqrt(mean (r_{k+1} - r_k)^2 / 2) estimates the
# log's own standard deviation s; the hypothesis predicts sqrt(se_log^2 + se_apx^2).
summary() {
  local out=$work/$1.out n=$2
  local chi p plow gap z0 outside scatter
  chi=$(sed -n 's/^sum of z^2 \([^ ]*\) .*/\1/p' "$out")
  p=$(sed -n 's/.*P(larger) = \([^)]*\)).*/\1/p' "$out")
  plow=$(sed -n 's/.*P(smaller) = \([^ ]*\) .*/\1/p' "$out")
  gap=$(sed -n 's/^mean of published - apx \([^ ]*\).*/\1/p' "$out")
  z0=$(sed -n 's/^z of the first policy (iteration [0-9]*) \(.*\)/\1/p' "$out")
  outside=$(sed -n 's/.*|z| > [^ ]* for \([0-9]* of [0-9]*\).*/\1/p' "$out")
  scatter=$(awk -F, -v n="$n" 'NR > 1 && $2 != "" && $1 >= 200 {
      r = $2 - $3; se = $4 * sqrt(n / 2000); s += sqrt(se * se + $4 * $4); m++
      if (m > 1) d += (r - prev) ^ 2
      prev = r }
    END { printf "%.2f", sqrt(d / (m - 1) / 2) / (s / m) }' "$work/$1.csv")
  if [ -z "$chi" ]; then echo "(failed: $(head -c 300 "$out"))"; return; fi
  echo "$chi | $p | $plow | $scatter | $gap | $z0 | $outside"
}
build() {  # build FILE [apx gridworld options...]
  local f=$1
  shift
  "$apx" gridworld "$@" -o "$f" 2>"$work/err" || { echo "apx gridworld $*: $(cat "$work/err")" >&2; exit 2; }
}

md="3,0:1/10 0,3:2/5 5,2:1/2"
ex="3,0:2/5 0,3:1/10 5,2:1/2"
build "$work/model-md.json" --starts "$md"
build "$work/model-ex.json" --starts "$ex"
build "$work/gen-md-lag.json" --starts "$md" --robot-lag
build "$work/gen-ex-lag.json" --starts "$ex" --robot-lag
build "$work/gen-uniform.json" --starts "$md" --uniform-start
build "$work/gen-uniform-lag.json" --starts "$md" --uniform-start --robot-lag

names=() labels=()
add() {  # add NAME LABEL MODEL GENERATOR
  crosscheck "$1" "$3" "$4" 10 "$samples"
  names+=("$1")
  labels+=("$2")
}
add md      "prior start, no lag, priors as gridworld.md (the paper's model)" "$work/model-md.json" -
add md-lag  "prior start, lag, priors as gridworld.md" "$work/model-md.json" "$work/gen-md-lag.json"
add md-u    "uniform start, no lag, priors as gridworld.md" "$work/model-md.json" "$work/gen-uniform.json"
add md-ul   "uniform start, lag, priors as gridworld.md (the published code as read)" "$work/model-md.json" "$work/gen-uniform-lag.json"
add ex      "prior start, no lag, priors exchanged (the paper's text)" "$work/model-ex.json" -
add ex-lag  "prior start, lag, priors exchanged" "$work/model-ex.json" "$work/gen-ex-lag.json"
add ex-u    "uniform start, no lag, priors exchanged" "$work/model-ex.json" "$work/gen-uniform.json"
add ex-ul   "uniform start, lag, priors exchanged" "$work/model-ex.json" "$work/gen-uniform-lag.json"

echo "Table 1: generator x estimator's priors, $samples trajectories per policy, T = 10 (100 logged policies)"
echo
echo "| hypothesis (trajectories drawn from; posteriors with) | sum of z^2 | P(chi-square larger) | P(chi-square smaller) | log's scatter / predicted (iterations >= 200) | mean published - apx (bits) | z at iteration 0 | \|z\| > 2.58 |"
echo "|---|---|---|---|---|---|---|---|"
for i in "${!names[@]}"; do echo "| ${labels[$i]} | $(summary "${names[$i]}" "$samples") |"; done

for i in "${!names[@]}"; do cp "$work/${names[$i]}.csv" "$out/${names[$i]}.csv"; done
for term in "pngcairo size 900,500 font ',11'|png" "svg size 900,500|svg"; do
  echo "set datafile separator ','"
  echo "set terminal ${term%|*}"
  echo "set output '$out.${term#*|}'"
  echo "set key outside bottom center horizontal"
  echo "set grid"
  echo "set xlabel 'iteration of the published run'"
  echo "set ylabel 'z of the published log (standard errors)'"
  echo "set title 'published log against the two best-fitting hypotheses ($samples trajectories per policy)'"
  echo "plot '$out/ex.csv' every ::1 using 1:5 with linespoints pt 7 ps 0.6 title \"${labels[4]}\", \\"
  echo "     '$out/md-ul.csv' every ::1 using 1:5 with linespoints pt 5 ps 0.6 title \"${labels[3]}\", \\"
  echo "     2.58 with lines dt 2 lc 'gray' notitle, -2.58 with lines dt 2 lc 'gray' notitle"
  echo "unset output"
done >"$work/fig.gp"
gnuplot "$work/fig.gp" 2>"$work/gp.err" || echo "(figure not drawn: $(cat "$work/gp.err"))" >&2

# Pairwise likelihood-ratio tests (Neyman-Pearson: the most powerful test between two simple
# hypotheses). Under hypothesis H the log's value at policy i is x_i ~ N(mu_i, s_i^2), mu from
# apx's estimate and s_i^2 = se_log^2 + se_apx^2 from apx's spread. With
#   Lambda = 2 log(L_A / L_B) = sum_i [ (x_i - mu_Bi)^2 / s_Bi^2 - (x_i - mu_Ai)^2 / s_Ai^2 + 2 log(s_Bi / s_Ai) ],
# per term, with u ~ N(0, 1), d = mu_A - mu_B and r = s_A^2 / s_B^2, under A
#   E = r + d^2 / s_B^2 - 1 + 2 log(s_B / s_A),  Var = 2 (r - 1)^2 + 4 s_A^2 d^2 / s_B^4,
# and under B the mirror image (Lambda's sign flipped). The table says where the observed
# Lambda falls under each.
echo
echo "Pairwise likelihood-ratio tests between the four hypotheses with the largest likelihood (Lambda = 2 log(L_A / L_B); > 0 favours A)"
echo
echo "| A | B | Lambda | expected if A (mean +- sd) | expected if B (mean +- sd) | Lambda in sds from A's expectation, from B's |"
echo "|---|---|---|---|---|---|"
loglik() {  # the Gaussian log-likelihood of the log under one hypothesis
  awk -F, -v n="$samples" 'NR > 1 && $2 != "" { se = $4 * sqrt(n / 2000); s = sqrt(se * se + $4 * $4); L += -0.5 * (($2 - $3) / s) ^ 2 - log(s) } END { printf "%.6f", L }' "$1"
}
best=$(for i in "${!names[@]}"; do echo "$(loglik "$work/${names[$i]}.csv") $i"; done | sort -g -r | head -4 | awk '{print $2}')
for i in $best; do
  for j in $best; do
    [ "$i" -lt "$j" ] || continue
    paste -d, "$work/${names[$i]}.csv" "$work/${names[$j]}.csv" | awk -F, -v n="$samples" -v A="${labels[$i]}" -v B="${labels[$j]}" '
      NR > 1 && $2 != "" {
        x = $2
        sea = $4 * sqrt(n / 2000); sa = sqrt(sea * sea + $4 * $4)
        seb = $12 * sqrt(n / 2000); sb = sqrt(seb * seb + $12 * $12)
        L += (x - $11) ^ 2 / sb ^ 2 - (x - $3) ^ 2 / sa ^ 2 + 2 * log(sb / sa)
        d = $3 - $11
        r = sa ^ 2 / sb ^ 2; EA += r + d ^ 2 / sb ^ 2 - 1 + 2 * log(sb / sa); VA += 2 * (r - 1) ^ 2 + 4 * sa ^ 2 * d ^ 2 / sb ^ 4
        r = sb ^ 2 / sa ^ 2; EB -= r + d ^ 2 / sa ^ 2 - 1 + 2 * log(sa / sb); VB += 2 * (r - 1) ^ 2 + 4 * sb ^ 2 * d ^ 2 / sa ^ 4
      }
      END { printf "| %s | %s | %.1f | %.1f +- %.1f | %.1f +- %.1f | %.1f, %.1f |\n", A, B, L, EA, sqrt(VA), EB, sqrt(VB), (L - EA) / sqrt(VA), (L - EB) / sqrt(VB) }'
  done
done
echo
echo "Table 2: variants of the model (generator = model), $variant_samples trajectories per policy"
echo
echo "| variant (T = 10 unless named) | sum of z^2 | P(chi-square larger) | P(chi-square smaller) | log's scatter / predicted (iterations >= 200) | mean published - apx (bits) | z at iteration 0 | \|z\| > 2.58 |"
echo "|---|---|---|---|---|---|---|---|"
v=0
variant() {  # variant LABEL HORIZON [apx gridworld options...]
  local label=$1 T=$2
  shift 2
  v=$((v + 1))
  build "$work/variant.json" "$@"
  crosscheck "variant$v" "$work/variant.json" - "$T" "$variant_samples"
  echo "| $label | $(summary "variant$v" "$variant_samples") |"
}
variant "the paper's model as gridworld.md pairs it: (3,0) 0.1, (0,3) 0.4, (5,2) 0.5" 10
variant "the same, T = 9" 9
variant "the same, T = 11" 11
variant "priors (3,0) 0.4, (0,3) 0.1, (5,2) 0.5: the paper's text, type 1 = (0,3)" 10 --starts "$ex"
variant "priors (3,0) 0.5, (0,3) 0.1, (5,2) 0.4" 10 --starts "3,0:1/2 0,3:1/10 5,2:2/5"
variant "priors (3,0) 0.1, (0,3) 0.5, (5,2) 0.4" 10 --starts "3,0:1/10 0,3:1/2 5,2:2/5"
variant "priors (3,0) 0.5, (0,3) 0.4, (5,2) 0.1" 10 --starts "3,0:1/2 0,3:2/5 5,2:1/10"
variant "priors (3,0) 0.4, (0,3) 0.5, (5,2) 0.1" 10 --starts "3,0:2/5 0,3:1/2 5,2:1/10"
variant "uniform prior 1/3 each (model and estimator)" 10 --starts "$md" --uniform-start
variant "start cells with i and j swapped: (0,3) 0.1, (3,0) 0.4, (2,5) 0.5" 10 --starts "0,3:1/10 3,0:2/5 2,5:1/2"
variant "robot temperature 0.1" 10 --temperature 0.1
variant "slip 1/20 each side" 10 --slip 1/20
variant "slip 1/5 each side" 10 --slip 1/5
variant "detection 4/5" 10 --detection 4/5
variant "detection 1" 10 --detection 1
variant "robot moves by the previous state's action, in model and estimator (--robot-lag)" 10 --robot-lag
variant "the superseded chain (--softmax-q last-sweep): NOT the published code's rule" 10 --softmax-q last-sweep
variant "the superseded chain, priors exchanged" 10 --softmax-q last-sweep --starts "$ex"

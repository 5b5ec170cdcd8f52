#!/usr/bin/env bash
# The CLI's threaded paths give the one-thread answer: exact (tree, merged, bounds), optimize
# (the two interval inductions side by side), sample and train. ThreadSanitizer runs this too
# (tools/sanitize.sh thread), so small cases: every kind of threaded run, not every size.
# Usage: cli_threads_test.sh APX SOURCE_DIR
set -u
apx=$1; m=$2/models; fail=0
check() { if ! eval "$2"; then echo "FAIL: $1"; fail=1; else echo "ok: $1"; fi; }
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
same() {  # name, then the command: its stdout with --threads 1 and with --threads 2 must agree (times aside)
  local name=$1; shift
  "$apx" "$@" --threads 1 2>"$tmp/err1" | grep -v -i -E 'seconds|threads|time' >"$tmp/one"; local r1=${PIPESTATUS[0]}
  "$apx" "$@" --threads 2 2>"$tmp/err2" | grep -v -i -E 'seconds|threads|time' >"$tmp/two"; local r2=${PIPESTATUS[0]}
  check "$name: exit 0, one and two threads print the same" \
    "[ $r1 -eq 0 ] && [ $r2 -eq 0 ] && cmp -s $tmp/one $tmp/two || { cat $tmp/err2; false; }"
}
for mode in tree merged bounds; do
  same "exact --mode $mode" exact "$m/memory2.json" "$m/memory2-logits.json" --horizon 4 --mode "$mode" --json --hessian
done
same "exact, a general POMDP" exact "$m/tiger.json" "$m/tiger-policy.json" --horizon 5 --mode merged --json
same "optimize --arithmetic interval" optimize "$m/memory2.json" --horizon 4 --arithmetic interval --json
same "sample" sample "$m/memory2.json" "$m/memory2-logits.json" --horizon 3 -M 400
"$apx" train "$m/memory2.json" --horizon 2 --memory 1 --iterations 5 --samples 50 --threads 1 --log "$tmp/l1" --output "$tmp/p1" >/dev/null 2>&1
"$apx" train "$m/memory2.json" --horizon 2 --memory 1 --iterations 5 --samples 50 --threads 2 --log "$tmp/l2" --output "$tmp/p2" >/dev/null 2>&1
check "train: the same policy on one and two threads" "cmp -s $tmp/p1 $tmp/p2"
exit $fail

#!/usr/bin/env bash
# CLI tests: progress bar, Ctrl-C. Usage: interrupt.sh APX SOURCE_DIR (ctest: cli-interrupt).
source "$(dirname "$0")/common.sh"

# A long run shows a progress bar with an ETA, and Ctrl-C stops it cleanly. The run takes hours
# on any machine and nothing but its live guards (counts, far off) can stop it early: no
# projection refuses it, so the signal always finds it running.
"$apx" exact "$m/memory2.json" "$m/memory2-policy.json" --horizon 9 --mode merged --hessian --progress always \
  --max-work 1e9 >/dev/null 2>"$tmp/err" &
pid=$!
sleep 3
kill -INT $pid
wait $pid
rc=$?
check "Ctrl-C: exit 130 with 'interrupted'" "[ $rc -eq 130 ] && grep -q 'apx: interrupted' $tmp/err"
check "progress bar with ETA after a second" "grep -q 'ETA' $tmp/err"
finish

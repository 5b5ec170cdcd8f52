#!/usr/bin/env bash
# Every file apx writes is written whole or not at all (files.hpp: write_file_whole): a failing
# write (no space, a read-only folder, a file size limit, a directory) is exit 2 with the reason
# and leaves no partial file and no temporary; an interrupted run leaves the old file.
# Usage: write_test.sh APX SOURCE_DIR
set -u
apx=$1; src=$2; m=$src/models; fail=0
check() { if ! eval "$2"; then echo "FAIL: $1"; fail=1; else echo "ok: $1"; fi; }
skip() { echo "skip: $1"; }
tmp=$(mktemp -d); chmod 755 "$tmp"; trap 'umount "$tmp/full" 2>/dev/null; rm -rf "$tmp"' EXIT
no_temporaries() { [ -z "$(find "$1" -name '*.part-*' -print -quit)" ]; }

# Commands that write files, each as: name, then the command with OUT standing for its file.
writers=(
  "gridworld -o|gridworld --rows 3 --cols 3 --obstacles '' --starts '0,0:1' --goals 2,2 --sensor '1,1' -o OUT"
  "train --output|train $m/memory2.json --horizon 2 --memory 1 --iterations 3 --samples 20 --log $tmp/ok-log.csv --output OUT"
  "optimize --table|optimize $m/memory2.json --horizon 3 --table OUT"
  "export drn -o|export drn $m/tiger.json $m/tiger-policy.json --horizon 3 -o OUT"
  "import pomdp -o|import pomdp $src/../shared/data/pomdp/1d.pomdp --rationalize 1e-6 -o OUT"
)
run() { eval "\"$apx\" ${1//OUT/$2}" >"$tmp/out" 2>"$tmp/err"; }

# a path that is a directory
for w in "${writers[@]}"; do
  name=${w%%|*}; cmd=${w#*|}
  mkdir -p "$tmp/adir"; run "$cmd" "$tmp/adir"
  check "$name to a directory: exit 2 saying so" "[ $? -eq 2 ] && grep -q 'is a directory' $tmp/err && no_temporaries $tmp"
done

# a full file system (a 16 KiB tmpfs in a private mount namespace), with an old file in place
if unshare -m true 2>/dev/null; then
  for w in "${writers[@]}"; do
    name=${w%%|*}; cmd=${w#*|}
    # the model files are over 16 KiB (gridworld's ~4 KiB: the old file and a filler take the rest)
    unshare -m bash -c "
      mkdir -p $tmp/full && mount -t tmpfs -o size=16k tmpfs $tmp/full || exit 99
      printf old > $tmp/full/target; head -c 14000 /dev/zero > $tmp/full/filler 2>/dev/null
      \"$apx\" ${cmd//OUT/$tmp/full/target} >$tmp/out 2>$tmp/err; rc=\$?
      echo \$rc > $tmp/rc; cat $tmp/full/target > $tmp/after; ls -a $tmp/full > $tmp/listing"
    if [ "$(cat "$tmp/rc" 2>/dev/null)" = 99 ]; then skip "$name on a full file system (no tmpfs mount here)"; continue; fi
    check "$name on a full file system: exit 2, the old file intact, no temporary" \
      "[ \"\$(cat $tmp/rc)\" = 2 ] && grep -q 'No space left' $tmp/err && [ \"\$(cat $tmp/after)\" = old ] && ! grep -q part- $tmp/listing"
  done
  # bounds mode's level checkpoints: the passes' states (megabytes at T=8) outgrow a 64 KiB tmpfs
  unshare -m bash -c "
    mkdir -p $tmp/full && mount -t tmpfs -o size=64k tmpfs $tmp/full || exit 99
    \"$apx\" exact $m/gridworld.json $m/gridworld-apx-trained.json --horizon 8 --mode bounds --arithmetic interval \
      --progress never --checkpoint $tmp/full/ck.json >$tmp/out 2>$tmp/err; echo \$? > $tmp/rc; ls -a $tmp/full > $tmp/listing"
  if [ "$(cat "$tmp/rc" 2>/dev/null)" != 99 ]; then
    check "exact --mode bounds --checkpoint on a full file system: exit 2 once a level's state does not fit, no temporary" \
      "[ \"\$(cat $tmp/rc)\" = 2 ] && grep -q 'cannot write the checkpoint: No space left' $tmp/err && ! grep -q part- $tmp/listing && [ ! -s $tmp/out ]"
  fi
else
  skip "full file system tests (unshare -m is not permitted here)"
fi

# a read-only folder (as another user when run as root: root ignores permissions)
mkdir -p "$tmp/ro"; printf old >"$tmp/ro/target"; chmod 555 "$tmp/ro"; chmod 644 "$tmp/ro/target"
as_user=""; [ "$(id -u)" -eq 0 ] && as_user="setpriv --reuid=65534 --regid=65534 --clear-groups"
if [ -n "$as_user" ] && ! $as_user true 2>/dev/null; then
  skip "read-only folder tests (cannot run as another user)"
else
  for w in "${writers[@]}"; do
    name=${w%%|*}; cmd=${w#*|}
    cmd=${cmd//$tmp\/ok-log.csv//dev/null/log.csv}  # the train log elsewhere: only the tested file may be the one refused
    eval "$as_user \"$apx\" ${cmd//OUT/$tmp/ro/target}" >"$tmp/out" 2>"$tmp/err"
    check "$name into a read-only folder: exit 2, the old file intact" \
      "[ $? -eq 2 ] && grep -q 'Permission denied\|Not a directory' $tmp/err && [ \"\$(cat $tmp/ro/target)\" = old ] && no_temporaries $tmp/ro"
  done
fi

# a file size limit (ulimit -f; SIGXFSZ ignored, so the write fails with EFBIG)
printf old >"$tmp/limited"
(trap '' XFSZ; ulimit -f 2; exec "$apx" gridworld -o "$tmp/limited") >"$tmp/out" 2>"$tmp/err"
check "gridworld past ulimit -f: exit 2 'File too large', the old file intact" \
  "[ $? -eq 2 ] && grep -q 'File too large' $tmp/err && [ \"\$(cat $tmp/limited)\" = old ] && no_temporaries $tmp"

# interrupted runs (Ctrl-C and a kill) leave the old files
for sig in INT KILL; do
  printf old >"$tmp/log.csv"; printf old >"$tmp/policy.json"
  "$apx" train "$m/memory2.json" --horizon 3 --memory 2 --iterations 100000000 --samples 200 \
    --log "$tmp/log.csv" --output "$tmp/policy.json" >/dev/null 2>&1 &
  pid=$!; sleep 1.5; kill -"$sig" "$pid"; wait "$pid"; rc=$?
  check "train stopped by SIG$sig (exit $rc): log and policy are the old files, no temporary" \
    "[ \"\$(cat $tmp/log.csv)\" = old ] && [ \"\$(cat $tmp/policy.json)\" = old ] && no_temporaries $tmp"
done
exit $fail

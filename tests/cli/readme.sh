#!/usr/bin/env bash
# CLI tests: tools/readme_check.py itself. Usage: readme.sh APX SOURCE_DIR (ctest: cli-readme).
source "$(dirname "$0")/common.sh"

# tools/readme-check.sh itself: a true block passes (timings may differ), a false one fails.
printf '%s\n' '<!-- check: fast -->' '```console' '$ printf "took 1.25 s\nvalue 42\nA\nB\n"' 'took 9 s' 'value 42' '...' '```' >"$tmp/true.md"
sed 's/^value 42$/value 43/' "$tmp/true.md" >"$tmp/false.md"
printf 'took 3 s\nvalue 42\nC\n' >"$tmp/stored.txt"
printf '%s\n' "<!-- check: stored $tmp/stored.txt -->" '```console' 'took 1 s' 'value 42' '...' '```' >"$tmp/stored.md"
python3 "$src/tools/readme_check.py" "$tmp/true.md" >"$tmp/out" 2>&1
check "readme-check: a block that matches (timings aside, '...' eliding) passes" "[ $? -eq 0 ] && grep -q '1 checked, 0 failed' $tmp/out"
python3 "$src/tools/readme_check.py" "$tmp/false.md" >"$tmp/out" 2>&1
check "readme-check: a block whose number differs fails (exit 1)" "[ $? -eq 1 ] && grep -q '^FAIL' $tmp/out"
python3 "$src/tools/readme_check.py" "$tmp/stored.md" >"$tmp/out" 2>&1
check "readme-check: a block matching its stored output passes" "[ $? -eq 0 ] && grep -q 'matches' $tmp/out"
# a stored output of two commands (the first makes what the second reads) reruns as one
printf '$ printf "made\\n" > %s/made.txt; cat %s/made.txt\nmade\n$ printf "read %%s\\n" "$(cat %s/made.txt)"\nread made\n[wall 1.00 s, peak memory 10 KB]\n' "$tmp" "$tmp" "$tmp" >"$tmp/two.txt"
printf '%s\n' "<!-- check: stored $tmp/two.txt -->" '```console' "\$ printf \"made\\n\" > $tmp/made.txt; cat $tmp/made.txt" 'made' '...' '```' >"$tmp/two.md"
rm -f "$tmp/made.txt"
python3 "$src/tools/readme_check.py" --all "$tmp/two.md" >"$tmp/out" 2>&1
check "readme-check --all: a stored output of two commands reruns, the first making the second's input" "[ $? -eq 0 ] && grep -q 'rerun reproduces' $tmp/out && grep -q '1 checked, 0 failed' $tmp/out"
# a stored rerun that differs fails and shows where: the stored line and the rerun's
printf '$ printf "value 42\\n"\nvalue 41\n' >"$tmp/differs.txt"
printf '%s\n' "<!-- check: stored $tmp/differs.txt -->" '```console' '$ printf "value 42\n"' 'value 41' '```' >"$tmp/differs.md"
python3 "$src/tools/readme_check.py" --all "$tmp/differs.md" >"$tmp/out" 2>&1
check "readme-check --all: a differing stored rerun fails with its diff" "[ $? -eq 1 ] && grep -q '^FAIL' $tmp/out && grep -qx '     -value 41' $tmp/out && grep -qx '     +value 42' $tmp/out"
printf '%s\n' 'before' '<!-- check: fast -->' '```console' '$ printf "value 42\nA\n"' 'value 43' '' '```' 'after' >"$tmp/update.md"
python3 "$src/tools/readme_check.py" --update "$tmp/update.md" >/dev/null 2>&1
python3 "$src/tools/readme_check.py" "$tmp/update.md" >"$tmp/out" 2>&1
check "readme-check --update: a differing block is rewritten with the actual output, which then passes" "[ $? -eq 0 ] && grep -q '1 checked, 0 failed' $tmp/out && grep -qx 'value 42' $tmp/update.md && grep -qx A $tmp/update.md && grep -qx after $tmp/update.md && ! grep -q 'value 43' $tmp/update.md"
finish

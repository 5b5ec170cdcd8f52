# Sourced by every tests/cli/*.sh: the binary, the source folder, check() and a scratch folder.
# The command line's contract: JSON on stdout only, one-line errors with exit code 2, refusals
# with 3. Each script is one ctest entry (cli-TOPIC, tests/CMakeLists.txt) with its labels and
# timeout.
set -u
apx=$1; src=$2; m=$src/models; fail=0
g=$src/models/gridworld.json; fin=$src/../shared/data/published-final-policy.json; d=$src/../shared/data/pomdp
check() { if ! eval "$2"; then echo "FAIL: $1"; fail=1; else echo "ok: $1"; fi; }
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
finish() { exit $fail; }

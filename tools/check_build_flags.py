#!/usr/bin/env python3
"""Checks the compile database: CGAL's -frounding-math is on the certified code and nowhere else.

Usage: tools/check_build_flags.py BUILD_DIR SOURCE_DIR   (exit 1, naming the files, on any mismatch)

Certified (must have the flag): src/numbers/* but the rationals (src/numbers/rational.cpp), the enumeration's exact and interval
instantiations (src/engine/enumeration/run_exact.cpp, run_interval.cpp, run_mpfi.cpp), bounds mode's two rules (src/engine/optimum/bounds.cpp, policy.cpp; not its level files), Proposition 1's LP (proofs/P1.cpp)
and the arithmetic's own tests (tests/certified/). Everything else must not: the sampler, the
JSON reader, models, policies, the uncertified double enumeration (run_double.cpp), the CLI,
the other proofs and tests.
"""
import json
import os
import sys
from fnmatch import fnmatch

CERTIFIED = ["src/numbers/directed.cpp", "src/numbers/enclosure.cpp", "src/numbers/interval.cpp", "src/numbers/log.cpp",
             "src/numbers/mpfi.cpp", "src/engine/enumeration/run_exact.cpp", "src/engine/enumeration/run_interval.cpp", "src/engine/enumeration/run_mpfi.cpp", "src/engine/optimum/bounds.cpp", "src/engine/bounds/policy.cpp", "proofs/P1.cpp", "tests/certified/*.cpp"]
MUST_EXIST_WITHOUT = ["src/numbers/rational.cpp", "src/sampling/sampler.cpp", "src/common/json_input.cpp", "src/model/model.cpp", "src/model/policy.cpp", "src/cli/main.cpp",
                      "src/engine/plan/evaluate.cpp", "src/engine/enumeration/run_double.cpp"]


def main():
    build, source = sys.argv[1], os.path.realpath(sys.argv[2])
    entries = json.load(open(os.path.join(build, "compile_commands.json")))
    seen, wrong = {}, []
    for e in entries:
        path = os.path.relpath(os.path.realpath(os.path.join(e["directory"], e["file"])), source)
        command = e.get("command") or " ".join(e.get("arguments", []))
        has = "-frounding-math" in command.split()
        seen[path] = has
        want = any(fnmatch(path, pattern) for pattern in CERTIFIED)
        if has != want:
            wrong.append(f"{path}: {'has' if has else 'lacks'} -frounding-math")
    for path in MUST_EXIST_WITHOUT:
        if path not in seen:
            wrong.append(f"{path}: not in the compile database")
    if not any(seen.get(p) for p in seen if p.startswith("src/numbers/")):
        wrong.append("src/numbers/: no certified file found")
    for w in wrong:
        print("build-flags:", w)
    print(f"build-flags: {len(seen)} files, {sum(seen.values())} with -frounding-math, {len(wrong)} wrong")
    return 1 if wrong else 0


if __name__ == "__main__":
    sys.exit(main())

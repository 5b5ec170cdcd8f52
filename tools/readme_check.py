#!/usr/bin/env python3
"""Runs the checkable command blocks of README.md and docs/*.md and compares their output with
the text, numbers included; only timings may differ.

A checkable block is a fenced block right after a marker line:

    <!-- check: fast -->                      run by `--fast` (CI) and `--all`
    <!-- check: slow -->                      run by `--all` only (minutes)
    <!-- check: stored figures/regen/X.txt --> the block quotes the stored output X.txt (written
                                               by tools/regenerate-experiment.sh: its "$ command"
                                               line, the output, a wall-time line) and must
                                               match it (always); `--all` also reruns the command
                                               and compares its output with X.txt

Inside the block, a line starting with "$ " is a command (run by bash in the repository root,
with build/ first on PATH, so `apx` is the binary just built); the lines up to the next command
are its expected output (stdout and stderr together). A line "..." in the expected text matches
any number of lines. Timings (a number followed by "s" or "ms", JSON "seconds") and peak memory
("peak memory N KB") match any number: they are the only things that vary by machine.

`--update` runs the fast blocks like `--fast` and writes each failing command's actual output
into the text in place of the expected one (not where the expected text elides lines with
"..."): for a change that alters printed numbers on purpose; review the diff before committing.
"""
import difflib
import os
import re
import subprocess
import sys

TIMING = re.compile(r"\b\d+(\.\d+)?(e[+-]?\d+)? ?(ms|s)\b")
MEMORY = re.compile(r"peak memory \d+ KB")
JSON_SECONDS = re.compile(r'"seconds": [0-9.e+-]+')
MARKER = re.compile(r"^<!-- check: (fast|slow|stored (\S+)) -->\s*$")


def normalize(line):
    line = JSON_SECONDS.sub('"seconds": <time>', line.rstrip())
    return MEMORY.sub("peak memory <KB>", TIMING.sub("<time>", line))


def print_difference(expected, actual, limit=40):
    """The first lines of a unified diff of what was stored and what the rerun printed (after
    normalize()), so that a failing rerun says where it differs."""
    e = [normalize(x) for x in expected]
    a = [normalize(x) for x in actual]
    lines = list(difflib.unified_diff(e, a, "stored", "rerun", lineterm="", n=1))
    for line in lines[:limit]:
        print("     " + line)
    if len(lines) > limit:
        print(f"     ... ({len(lines) - limit} more diff lines)")


def matches(expected, actual):
    """expected may hold '...' lines (any number of lines); compared after normalize()."""
    e = [normalize(x) for x in expected]
    a = [normalize(x) for x in actual]
    # strip trailing empty lines on both sides
    while e and not e[-1]:
        e.pop()
    while a and not a[-1]:
        a.pop()
    memo = {}

    def go(i, j):
        if (i, j) in memo:
            return memo[(i, j)]
        if i == len(e):
            r = j == len(a)
        elif e[i] == "...":
            r = any(go(i + 1, k) for k in range(j, len(a) + 1))
        else:
            r = j < len(a) and e[i] == a[j] and go(i + 1, j + 1)
        memo[(i, j)] = r
        return r

    sys.setrecursionlimit(100000)
    return go(0, 0)


def blocks(path):
    lines = open(path, encoding="utf-8").read().split("\n")
    i = 0
    while i < len(lines):
        m = MARKER.match(lines[i])
        if not m:
            i += 1
            continue
        start = i + 1
        if start >= len(lines) or not lines[start].startswith("```"):
            raise SystemExit(f"{path}:{i + 1}: a check marker must be followed by a fenced block")
        end = start + 1
        while end < len(lines) and not lines[end].startswith("```"):
            end += 1
        body = lines[start + 1:end]
        kind = m.group(1).split()[0]
        yield {"file": path, "line": start + 2, "kind": kind, "stored": m.group(2), "body": body}
        i = end + 1


def commands(body, positions=None):
    """[(command, expected lines)]; with a list `positions`, appends each command's body index"""
    out = []
    for k, line in enumerate(body):
        if line.startswith("$ "):
            out.append((line[2:], []))
            if positions is not None:
                positions.append(k)
        elif out:
            out[-1][1].append(line)
        elif line.strip():
            raise ValueError("text before the first '$ ' command")
    return out


def run(cmd, root, env):
    p = subprocess.run(["bash", "-o", "pipefail", "-c", cmd], cwd=root, env=env, stdout=subprocess.PIPE,
                       stderr=subprocess.STDOUT, text=True)
    return p.returncode, p.stdout.split("\n")


def without_trailing_blanks(lines):
    lines = list(lines)
    while lines and not lines[-1].strip():
        lines.pop()
    return lines


def rerun_stored(text, root, env):
    """A stored output's commands ("$ " lines, in order: a file may make what the next one reads)
    rerun: (the stored output, the actual one), each command's output without its trailing blank
    lines, as the stored file holds them."""
    actual = []
    for c in [x[2:] for x in text if x.startswith("$ ")]:
        rc, out = run(c, root, env)
        actual += without_trailing_blanks(out)
    # the stored file less its command lines and what the regeneration script adds (wall time,
    # memory, exit status)
    recorded = [x for x in text if not x.startswith(("$ ", "[wall ", "[exit ", "Command exited with"))]
    return without_trailing_blanks(recorded), actual


def main():
    args = sys.argv[1:]
    mode = "--fast"
    if args and args[0] in ("--fast", "--all", "--list", "--update"):
        mode = args.pop(0)
    root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    files = args or ["README.md"] + sorted(
        os.path.join("docs", f) for f in os.listdir(os.path.join(root, "docs")) if f.endswith(".md"))
    env = dict(os.environ)
    env["PATH"] = os.path.join(root, "build") + os.pathsep + env.get("PATH", "")
    failures = checked = skipped = 0
    updates = {}  # file -> [(first line index, expected line count, new lines)]
    for f in files:
        for b in blocks(os.path.join(root, f)):
            where = f"{f}:{b['line']}"
            if b["kind"] == "stored":
                if mode == "--list":
                    print(f"stored {where}: {b['stored']}")
                    continue
                stored = os.path.join(root, b["stored"])
                if not os.path.exists(stored):
                    print(f"FAIL {where}: stored output {b['stored']} is missing")
                    failures += 1
                    continue
                text = open(stored, encoding="utf-8").read().split("\n")
                if not matches(b["body"], text):  # the block quotes the file, its "$ command" line included
                    print(f"FAIL {where}: the block differs from {b['stored']}")
                    failures += 1
                    continue
                checked += 1
                if mode != "--all":
                    print(f"ok   {where}: matches {b['stored']}")
                    continue
                recorded, actual = rerun_stored(text, root, env)
                ok = matches(recorded, actual)
                print(f"{'ok  ' if ok else 'FAIL'} {where}: rerun reproduces {b['stored']}")
                if not ok:
                    print_difference(recorded, actual)
                failures += not ok
                continue
            positions = []
            try:
                cmds = commands(b["body"], positions)
            except ValueError as e:
                print(f"FAIL {where}: {e}")
                failures += 1
                continue
            if mode == "--list":
                for c, _ in cmds:
                    print(f"{b['kind']:6} {where}: {c}")
                continue
            if b["kind"] == "slow" and mode != "--all":
                skipped += 1
                continue
            for (c, expected), pos in zip(cmds, positions):
                rc, actual = run(c, root, env)
                ok = matches(expected, actual)
                checked += 1
                if ok:
                    print(f"ok   {where}: {c}")
                elif mode == "--update" and "..." not in expected:
                    new = [x.rstrip() for x in actual]
                    while new and not new[-1]:
                        new.pop()
                    n_expected = len(expected)
                    while n_expected and not expected[n_expected - 1].strip():
                        n_expected -= 1
                    # the block's body starts at file line b["line"] (1-based)
                    updates.setdefault(f, []).append((b["line"] - 1 + pos + 1, n_expected, new))
                    print(f"UPDATED {where}: {c}")
                else:
                    failures += 1
                    print(f"FAIL {where}: {c} (exit {rc})")
                    print("  expected:")
                    for x in expected:
                        print("    " + x)
                    print("  actual:")
                    for x in actual:
                        print("    " + x)
    for f, edits in updates.items():
        path = os.path.join(root, f)
        lines = open(path, encoding="utf-8").read().split("\n")
        for first, count, new in sorted(edits, reverse=True):
            lines[first:first + count] = new
        open(path, "w", encoding="utf-8").write("\n".join(lines))
    if mode != "--list":
        print(f"{checked} checked, {failures} failed, {skipped} slow blocks skipped (--all runs them)")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())

"""The `apx` command of an installed package: the CLI binary that `pip install .` put beside it."""
import os
import pathlib
import sys


def executable():
    """The path of the bundled CLI (apx/bin/apx)."""
    return str(pathlib.Path(__file__).resolve().parent / "bin" / "apx")


def main():
    path = executable()
    if not os.access(path, os.X_OK):
        sys.exit(f"apx: error: the CLI is not in this install ({path}) (fix: pip install . from apx's source folder)")
    os.execv(path, [path] + sys.argv[1:])

"""The options the CLI and Python share (include/apx/common/options.hpp) against both: every entry's
default is the Python function's, its flag is in the command's --help, and a value outside its
range (or choices) is refused by the CLI and by Python alike."""
import inspect
import pathlib
import subprocess

import pytest

import apx
from apx import _apx

ROOT = pathlib.Path(__file__).resolve().parents[2]
MODELS = ROOT / "models"
CLI = ROOT / "build" / "apx"
TABLE = [o for o in _apx.options() if o["command"] != "*"]

PYTHON = {"exact": [apx.exact], "optimize": [apx.optimize], "sample": [apx.sample], "train": [apx.train],
          "verify": [apx.verify], "check-values": [apx.check_values],
          "import": [apx.Model.import_pomdp, apx.Model.import_drn]}
M, P = str(MODELS / "memory2.json"), str(MODELS / "memory2-policy.json")
CLI_ARGS = {"exact": ["exact", M, P, "-T", "1"], "optimize": ["optimize", M, "-T", "1"],
            "sample": ["sample", M, P, "-T", "1"], "train": ["train", M, "-T", "1"], "verify": ["verify"],
            "check-values": ["check-values", M, P, "-T", "1", "--values", "v.json"],
            "import": ["import", "pomdp", str(ROOT.parent / "shared" / "data" / "pomdp" / "tiger.symbolic.pomdp")]}


def table_default(o):
    text = o["default"]
    return {"flag": lambda: text == "true", "integer": lambda: int(text),
            "number": lambda: float(text) if text else None, "choice": lambda: text}[o["kind"]]()


def outside(o):
    """A value the option's range (or choices) refuses, as text."""
    if o["kind"] == "choice":
        return "bogus"
    if o["kind"] == "integer":
        return str(int(o["max"]) + 1) if o["max"] < 1e19 else "-1"
    if o["max_open"]:
        return repr(o["max"])
    return "0" if o["min_open"] and not o["zero_means_none"] else repr(o["min"] - 1)


def ids(o):
    return o["command"] + ":" + o["name"]


def test_the_table_covers_every_shared_command():
    assert {o["command"] for o in TABLE} == set(PYTHON)
    assert len({(o["command"], o["name"]) for o in TABLE}) == len(TABLE)


@pytest.mark.parametrize("o", TABLE, ids=ids)
def test_python_declares_the_tables_default(o):
    for fn in PYTHON[o["command"]]:
        parameters = inspect.signature(fn).parameters
        assert o["name"] in parameters, f"{fn.__qualname__} lacks {o['name']}"
        assert parameters[o["name"]].default == table_default(o), f"{fn.__qualname__}({o['name']})"


@pytest.mark.parametrize("command", sorted(PYTHON))
def test_the_cli_declares_every_flag(command):
    help_text = subprocess.run([str(CLI)] + CLI_ARGS[command][:2 if command == "import" else 1] + ["--help"],
                               capture_output=True, text=True).stdout
    for o in TABLE:
        if o["command"] == command:
            assert o["flag"] in help_text, f"apx {command} --help lacks {o['flag']}"


@pytest.mark.parametrize("o", [o for o in TABLE if o["kind"] != "flag"], ids=ids)
def test_both_refuse_a_value_outside_the_range(o, tmp_path):
    bad = outside(o)
    cli = subprocess.run([str(CLI)] + CLI_ARGS[o["command"]] + [o["flag"], bad], capture_output=True, text=True,
                         cwd=tmp_path)
    assert cli.returncode != 0 and o["flag"] in cli.stderr, cli.stderr
    value = bad if o["kind"] == "choice" else float(bad)
    with pytest.raises(apx.InputError, match=o["name"]):
        apx._translate(_apx.check_option, o["command"], o["name"], value)
    # and the default passes the library's check
    if o["default"]:
        apx._translate(_apx.check_option, o["command"], o["name"],
                       o["default"] if o["kind"] == "choice" else float(o["default"]))


def test_python_refuses_through_the_functions_themselves():
    m = apx.Model.load(MODELS / "memory2.json")
    p = apx.Policy.load(MODELS / "memory2-policy.json", m)
    with pytest.raises(apx.InputError, match="threads"):
        apx.exact(m, p, 1, threads=5000)
    with pytest.raises(apx.InputError, match="width"):
        apx.exact(m, p, 1, width=0)
    with pytest.raises(apx.InputError, match="rationalize"):  # the CLI's [0, 1), not only >= 0
        apx.Model.import_pomdp(ROOT.parent / "shared" / "data" / "pomdp" / "tiger.symbolic.pomdp", rationalize=1)
    with pytest.raises(apx.InputError, match="memory"):
        apx.train(m, 1, memory=9, iterations=0)
    with pytest.raises(apx.InputError, match="model_class"):
        apx.verify(model_class="all")

"""apx's errors, the calls into the module that raise them, and the shared option defaults."""
from . import _apx


class InputError(ValueError):
    """A model, policy or option apx cannot take; the message names the place and the fix."""


class TooLarge(RuntimeError):
    """Work refused before it starts (or by a live guard); the message says what would fit."""


def _table_default(entry):
    text, kind = entry["default"], entry["kind"]
    if kind == "flag":
        return text == "true"
    if kind == "integer":
        return int(text)
    if kind == "number":
        return float(text) if text else None
    return text


# The options apx and its CLI share, declared once in the library (include/apx/common/options.hpp):
# every default below is read from there.
_DEFAULTS = {(o["command"], o["name"]): _table_default(o) for o in _apx.options()}


def _d(command, name):
    return _DEFAULTS[(command, name)] if (command, name) in _DEFAULTS else _DEFAULTS[("*", name)]


def _translate(call, *args, **kwargs):
    try:
        return call(*args, **kwargs)
    except _apx.InputError as e:
        raise InputError(str(e)) from None
    except _apx.WorkRefused as e:
        raise TooLarge(str(e)) from None

"""apx.optimize: the best policy of all."""
import json
import math

from . import _apx
from ._common import _d, _translate
from ._enclosures import Enclosure


class Optimum:
    """What apx.optimize returns: .optimum (the Enclosure of min over all observation-based
    policies of H(S0 | Y_{0:T})), .arithmetic, .beliefs_per_step, .seconds, .ties, and .table,
    an optimal deterministic policy as {history (tuple of observation names): action name} over
    the histories it reaches. .bounded_from: past the horizon that fits (and at math.inf), the
    horizon d the optimum is bounded from (docs/horizon.md: below by the genie's optimum, above by
    the optimum at d, which .table attains at every longer horizon); None when computed."""

    def __init__(self, d):
        self.arithmetic = d["arithmetic"]
        self.optimum = Enclosure(d["optimum"], self.arithmetic)
        self.beliefs_per_step = list(d["beliefs_per_step"])
        self.seconds = d["seconds"]
        self.ties = d["ties"]
        self.notes = list(d.get("notes", []))  # what auto decided, one line each
        self.bounded_from = d["bounded_from"] if d.get("bounded_from", -1) >= 0 else None
        self.table = {tuple(r["history"]): r["action"] for r in json.loads(d["table"]).get("rows", [])}

    def __repr__(self):
        return "apx.Optimum(%r)" % (self.optimum,)


def optimize(model, horizon, arithmetic=_d("optimize", "arithmetic"), precision=128,
             max_beliefs=_d("optimize", "max_beliefs"), threads=_d("optimize", "threads"),
             log_base=_d("optimize", "log_base"), max_seconds=_d("optimize", "max_seconds"), progress=None):
    """The best policy of all, as `apx optimize`: backward induction over exact beliefs
    (arithmetic exact) or certified interval bounds (interval); auto takes exact when short exact
    runs project its rational beliefs within 100 MB (counts, the same library function as the
    CLI: optimize_auto); max_seconds (0: none) stops a longer run with TooLarge. Releases the GIL;
    Ctrl-C raises KeyboardInterrupt. progress(fraction, stage), if given, is called as the
    levels advance (with the GIL): fraction is the share of the run's projected time, so it may
    step back when a level grows more than the last; an exception raised in it stops the run.
    horizon may be math.inf; past what fits the optimum is bounded (.bounded_from)."""
    T = _apx.infinite_horizon if horizon == math.inf else int(horizon)
    return Optimum(_translate(_apx.optimize, model._m, T, arithmetic, int(precision), float(max_beliefs),
                              int(threads), str(log_base), float(max_seconds), progress))

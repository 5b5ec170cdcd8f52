"""apx.verify: the paper's claims as printed."""
from fractions import Fraction
import json

from . import _apx
from ._common import _d, _translate


class Claim:
    """One row of apx.verify: .id, .model_class ("paper" or "general"), .verdict ("HOLDS",
    "REFUTED" or "INCONCLUSIVE"), .statement, .equation, .arithmetic, .cases, .comparisons,
    .deviation (lower, upper as exact Fractions), .counterexample (a dict, or None) and .evidence."""

    def __init__(self, d):
        self.id, self.model_class, self.verdict = d["id"], d["class"], d["verdict"]
        self.statement, self.equation, self.arithmetic = d["statement"], d["equation"], d["arithmetic"]
        self.cases, self.comparisons, self.evidence = d["cases"], d["comparisons"], d["evidence"]
        try:
            self.deviation = tuple(Fraction(x) for x in d["deviation"])
        except ValueError:  # a statistical claim's deviation is a double's text
            self.deviation = tuple(float(x) for x in d["deviation"])
        self.counterexample = json.loads(d["counterexample"])

    def __repr__(self):
        return "apx.Claim(%s, %s, %s)" % (self.id, self.model_class, self.verdict)


def verify(claims=None, models="models", seed=_d("verify", "seed"), cases=_d("verify", "cases"),
           general_cases=_d("verify", "general_cases"), max_horizon=_d("verify", "max_horizon"),
           model_class=_d("verify", "model_class")):
    """`apx verify`: the paper's claims checked as printed, on the paper's class and (for the
    claims that carry over) on general POMDPs. claims: a list of ids (default all);
    model_class: "paper", "general" or "both". Returns a list of Claim."""
    _translate(_apx.check_option, "verify", "model_class", str(model_class))
    rows = _translate(_apx.verify, list(claims or []), str(models), int(seed), int(cases), int(general_cases),
                      int(max_horizon), model_class != "general", model_class != "paper")
    return [Claim(d) for d in rows]

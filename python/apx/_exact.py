"""apx.exact and what checks against it: the posterior table and other implementations' values."""
from fractions import Fraction
import json
import math

from . import _apx
from ._common import InputError, _d, _translate
from ._enclosures import Enclosure, EnclosureArray
from ._models import Model, Policy, _exact_tree


class Result:
    """What apx.exact returns. .arithmetic ("exact", "interval" or "double") produced every number."""

    def __init__(self, d, policy):
        self.arithmetic = d["arithmetic"]
        self.mode = d["mode"]
        self.log_base = d["log_base"]
        self.horizon = math.inf if d["horizon"] == _apx.infinite_horizon else d["horizon"]
        self.precision_bits = d["precision_bits"]
        self.sequences = int(d["sequences"]) if d["sequences"] else None  # not counted past the horizon that fits
        self.seconds = d["seconds"]
        self.notes = list(d.get("notes", []))  # what auto decided (mode, precision), one line each
        self.precision_choice = d.get("precision_choice")  # auto's first pass, when it made one
        bits = self.precision_bits
        self.entropy = Enclosure(d["entropy"], self.arithmetic, bits)
        # Past the horizon that fits (and at math.inf): H is bounded, not computed (docs/horizon.md).
        # A dict: gap, depth, reached_horizon, cut_mass, unexpanded_nodes, future_classes,
        # stopped_by, level_lower and level_upper (per level, the bounds it gives); None otherwise.
        self.horizon_bounds = d.get("horizon_bounds")
        # An imported model (apx import): its file horizon beside apx's, as the CLI prints it: a
        # dict horizon (math.inf at the infinite one), whole_file_steps, text; None otherwise.
        self.file_horizon = d.get("file_horizon")
        q, a = policy._p.n_memory, policy._p.n_actions
        self.gradient = EnclosureArray(d["gradient"], (q, a), self.arithmetic, bits) if d["gradient"] else None
        self.hessian = EnclosureArray(d["hessian"], (q * a, q * a), self.arithmetic, bits) if d["hessian"] else None

    def __repr__(self):
        if self.horizon_bounds is not None:
            return "apx.Result(H in %r (bounds, not exact), depth=%d)" % (self.entropy, self.horizon_bounds["depth"])
        return "apx.Result(H=%r, mode=%s, sequences=%d)" % (self.entropy, self.mode, self.sequences)


def _pair(model, policy):
    """The policy must have been made for a model with these observations and actions."""
    if not isinstance(model, Model) or not isinstance(policy, Policy):
        raise InputError("give an apx.Model and an apx.Policy")
    if policy._p.n_obs != len(model.observations) or policy._p.n_actions != len(model.actions) or \
            (policy._model is not model and (policy._model.observations != model.observations or
                                             policy._model.actions != model.actions)):
        raise InputError("the policy was made for a model with other observations or actions (%s; %s): load it "
                         "with this model" % (policy._model.observations, policy._model.actions))


def _exact_dict(model, policy, horizon, arithmetic=_d("exact", "arithmetic"), mode=_d("exact", "mode"), gradient=True,
                hessian=_d("exact", "hessian"), threads=_d("exact", "threads"), precision=None,
                log_base=_d("exact", "log_base"), max_work=_d("exact", "max_work"), max_seconds=_d("exact", "max_seconds"),
                width=_d("exact", "width"), gap=_d("exact", "gap"), progress=None):
    """apx.exact's raw result (a dict of texts), for apx.exact and the cached fixture."""
    _pair(model, policy)
    T = _apx.infinite_horizon if horizon == math.inf else int(horizon)
    return _translate(_apx.exact, model._m, policy._p, T, arithmetic, mode, bool(gradient), bool(hessian),
                      int(threads), 0 if precision is None else int(precision), str(log_base), float(max_work),
                      float(max_seconds), float(width), float(gap), progress)


def exact(model, policy, horizon, arithmetic=_d("exact", "arithmetic"), mode=_d("exact", "mode"), gradient=True,
          hessian=_d("exact", "hessian"), threads=_d("exact", "threads"), precision=None, log_base=_d("exact", "log_base"),
          max_work=_d("exact", "max_work"), max_seconds=_d("exact", "max_seconds"), width=_d("exact", "width"),
          gap=_d("exact", "gap"), progress=None):
    """H(S0 | Y_{0:horizon}) with its gradient (and Hessian) in the policy's logits, as `apx
    exact` computes them, with its choices (the same library function): arithmetic auto is exact
    for rational-probability policies and otherwise certified intervals at the precision that
    reaches `width` (double intervals when the width allows, else MPFI, its bits chosen from a
    first pass); exact, interval or double (uncertified) as asked. precision: MPFI bits (None:
    128, or auto's choice). mode: auto (tree or merged by a plan, bounds mode when those would
    not fit the budget), tree, merged or bounds. threads: 0 (every core, the CLI's default) or
    a count; the numbers do not depend on it. The plan is made from counts, never from time:
    max_seconds (0: none) only stops a run that takes longer (TooLarge). What was decided is in
    Result.notes.
    horizon may be math.inf. Past the horizon that fits, and there, H is bounded rather than
    computed (Result.horizon_bounds says how): the levels that fit give a certified interval,
    and the run stops once it is at most `gap` wide (0: at the horizon or the budget).
    Releases the GIL while it runs; Ctrl-C raises KeyboardInterrupt.
    progress(fraction, stage), if given, is called as the run advances (with the GIL; from the
    engine's threads); an exception raised in it stops the run and propagates."""
    return Result(_exact_dict(model, policy, horizon, arithmetic, mode, gradient, hessian, threads, precision, log_base,
                              max_work, max_seconds, width, gap, progress), policy)


def posterior(model, policy, horizon, max_rows=1e5):
    """`apx exact --posterior`: every sequence y = (a_{0:T}, o_{0:T}) with P(y) > 0, exactly, as
    a list of dicts {"actions": [...], "observations": [...], "probability": Fraction,
    "posterior": {initial state: Fraction}} (P(s0 | y) over the initial states). Needs a
    rational-probability policy (a logits policy's probabilities are irrational); refused
    (TooLarge) beyond max_rows sequences."""
    _pair(model, policy)
    rows = _translate(_apx.posterior_table, model._m, policy._p, int(horizon), float(max_rows))
    states = model.states
    support = [states[s] for s in _apx.initial_support(model._m)]
    return [{"actions": [model.actions[a] for a in acts], "observations": [model.observations[o] for o in obs],
             "probability": Fraction(p), "posterior": dict(zip(support, (Fraction(x) for x in post)))}
            for acts, obs, p, post in rows]


class CheckedValue:
    """One number of apx.check_values: .name ("H", "dH/dtheta [h] a", "d2H/dtheta [h] a dtheta
    [h'] b"), .value (the exact Fraction apx read), .text (as given), .enclosure (apx's
    Enclosure), .error (the distance from the value to the enclosure, a Fraction; 0 inside it),
    .ulps (that distance in ulps of the value as a double) and .outside (error > tolerance)."""

    __slots__ = ("name", "text", "value", "enclosure", "error", "ulps", "outside")

    def __init__(self, d, arithmetic):
        self.name, self.text, self.value = d["name"], d["text"], Fraction(d["value"])
        self.enclosure = Enclosure(d["enclosure"], arithmetic)
        self.error, self.ulps, self.outside = Fraction(d["error"]), d["ulps"], d["outside"]

    def shown(self):
        """The value as a float's repr when it is one (exactly), else the text it was given as."""
        f = float(self.value)
        return repr(f) if Fraction(f) == self.value else self.text

    def __repr__(self):
        return "CheckedValue(%s = %s, error %.3g ulps%s)" % (self.name, self.shown(), self.ulps,
                                                            ", OUTSIDE" if self.outside else "")


class ValuesCheck:
    """What apx.check_values returns: .passed (every error within the tolerance; also bool()),
    .values (CheckedValue, worst first), .arithmetic of apx's enclosures, .tolerance; .table()
    is the table `apx check-values` prints."""

    def __init__(self, d, tolerance):
        self.arithmetic, self.precision_bits, self.passed = d["arithmetic"], d["precision_bits"], d["pass"]
        self.tolerance = tolerance
        self.values = [CheckedValue(r, self.arithmetic) for r in d["values"]]

    def __bool__(self):
        return self.passed

    def table(self):
        """The table `apx check-values` prints: quantity, value, distance to the enclosure, ulps."""
        rows = [(c.name, c.shown(), "%.6g" % float(c.error), "%.6g" % c.ulps, "   OUTSIDE" if c.outside else "")
                for c in self.values]
        head = ("quantity", "value", "abs error", "ulps", "")
        widths = [max(len(r[i]) for r in rows + [head]) for i in range(3)]
        lines = ["apx enclosures: %s (%s)" % (self.arithmetic, "certified" if self.arithmetic != "double" else
                                               "NOT certified"),
                 "errors are distances to the certified enclosure, worst first; tolerance %g" % self.tolerance, ""]
        for r in [head] + rows:
            lines.append("  ".join(r[i].ljust(widths[i]) for i in range(3)) + "  " + r[3] + r[4])
        lines += ["", "%s: %d numbers checked" % ("PASS" if self.passed else "FAIL", len(self.values))]
        return "\n".join(lines)

    def __repr__(self):
        return "apx.ValuesCheck(%s, %d numbers, worst %.3g ulps)" % (
            "PASS" if self.passed else "FAIL", len(self.values), max((c.ulps for c in self.values), default=0))


def _values_document(model, policy, values):
    """A values dict in the check-values file's shape; "gradient" may also be an array shaped like
    the logits (memory states x actions, apx's order) and "hessian" a (D, D) array."""
    import numpy as np
    doc = dict(values)
    states, actions = policy.memory_states, model.actions
    param = [{"history": list(h), "action": a} for h in states for a in actions]

    def is_array(x):
        return isinstance(x, np.ndarray) or (isinstance(x, (list, tuple)) and x and not isinstance(x[0], dict))

    if "gradient" in doc and is_array(doc["gradient"]):
        g = np.asarray(doc["gradient"], dtype=object).reshape(-1)
        if g.size != len(param):
            raise InputError("the gradient array has %d entries; the policy has %d logits (%d memory states x %d "
                             "actions)" % (g.size, len(param), len(states), len(actions)))
        doc["gradient"] = [dict(param[k], value=g[k]) for k in range(g.size)]
    if "hessian" in doc and is_array(doc["hessian"]):
        h = np.asarray(doc["hessian"], dtype=object)
        if h.shape != (len(param), len(param)):
            raise InputError("the Hessian array must have shape (%d, %d), not %s" % (len(param), len(param), h.shape))
        doc["hessian"] = [{"row": param[i], "col": param[j], "value": h[i, j]}
                          for i in range(len(param)) for j in range(len(param))]
    return _exact_tree(doc, None)


def check_values(model, policy, horizon, values, tolerance=_d("check-values", "tolerance"), require=None,
                 log_base=_d("check-values", "log_base"), threads=2):
    """`apx check-values`: another implementation's H, gradient and Hessian against apx's
    certified enclosures (exact for rational-probability policies, else MPFI at 128 bits).
    values: the path of a values file (docs/formats.md), or a dict of that shape, where
    "gradient" may also be an array shaped like the logits and "hessian" a (D, D) array; a float
    is its exact double. A value passes when its distance to the enclosure is at most
    `tolerance`. require: parts that must be present ("gradient", "hessian"). An unknown key, a
    duplicate, or a memory state or action the policy lacks is an InputError. Returns a
    ValuesCheck (falsy when a value is outside); apx.testing raises instead."""
    import os
    _pair(model, policy)
    if isinstance(values, (str, os.PathLike)):
        text, where, is_file = "", str(values), True
    elif isinstance(values, dict):
        text, where, is_file = json.dumps(_values_document(model, policy, values)), "<values>", False
    else:
        raise InputError("values must be a path or a dict, not %s" % type(values).__name__)
    require = [require] if isinstance(require, str) else list(require or [])
    return ValuesCheck(_translate(_apx.check_values, model._m, policy._p, int(horizon), text, where, is_file,
                                  float(tolerance), require, str(log_base), int(threads)), float(tolerance))

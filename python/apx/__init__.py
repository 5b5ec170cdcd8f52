"""apx from Python: certified H(S0 | Y_{0:T}), its gradient and Hessian, without sampling.

    import apx
    m = apx.Model.load("models/memory2.json")
    p = apx.Policy.load("models/memory2-policy.json", m)
    r = apx.exact(m, p, horizon=3)
    r.entropy            # Enclosure: .lower, .upper (exact Fractions), .mid, .width, `x in r.entropy`
    r.gradient.mid       # NumPy array (memory states x actions), like the policy's logits

Numbers go in exactly: a Fraction, an int or a string ("1/3", "0.15") is the rational it
spells; a float is the exact value of the double, unless `rationalize=TOL` asks for the simplest
fraction within TOL of it. Every result says which arithmetic produced it (`.arithmetic`).
"""
from fractions import Fraction
import json
import numbers

from . import _apx

__all__ = ["Model", "Policy", "Enclosure", "EnclosureArray", "Result", "exact", "memory_states",
           "optimize", "Optimum", "gridworld", "sample", "Sampled", "train", "verify", "Claim", "posterior", "check_values", "ValuesCheck", "CheckedValue", "InputError", "TooLarge", "exact_text"]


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


# The options apx and its CLI share, declared once in the library (include/apx/options.hpp):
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


def exact_text(x, rationalize=None):
    """The exact rational text of x: Fraction, int, str as they are; a float as the exact value
    of the double (or, with rationalize=TOL, the simplest fraction within TOL of it)."""
    if isinstance(x, bool):
        raise InputError("a bool is not a probability")
    if isinstance(x, str):
        return x
    if isinstance(x, Fraction) or isinstance(x, numbers.Integral):
        q = Fraction(x)
        return str(q.numerator) if q.denominator == 1 else "%d/%d" % (q.numerator, q.denominator)
    if isinstance(x, numbers.Real):  # float, numpy floating
        q = Fraction(float(x))       # exact: every double is m 2^e
        text = "%d/%d" % (q.numerator, q.denominator)
        if rationalize is not None:
            text = _translate(_apx.simplest_rational_within, text, exact_text(Fraction(rationalize)))
        return text
    raise InputError("%r is not a number apx reads (give a Fraction, an int, a float or a string)" % (x,))


def _exact_tree(obj, rationalize):
    """Every number of a nested dict/list replaced by its exact text."""
    if isinstance(obj, dict):
        return {k: _exact_tree(v, rationalize) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_exact_tree(v, rationalize) for v in obj]
    if isinstance(obj, (str, bool)) or obj is None:
        return obj
    return exact_text(obj, rationalize)


class Model:
    """An apx-model/1 model (the paper's class or a general POMDP), held exactly."""

    def __init__(self, native):
        self._m = native

    @classmethod
    def load(cls, path):
        """An apx-model/1 file (JSON); an error names the file, the JSON path and the fix."""
        return cls(_translate(_apx.load_model, str(path)))

    @classmethod
    def from_dict(cls, d, rationalize=None, name="<dict>"):
        """A dict in the apx-model/1 shape; numbers as Fractions, ints, floats or strings."""
        tree = dict(d)
        tree.setdefault("format", "apx-model/1")
        for key in ("initial", "transition", "transition_by_action", "emission"):
            if key in tree:
                tree[key] = _exact_tree(tree[key], rationalize)
        return cls(_translate(_apx.model_from_json_text, json.dumps(tree), name))

    @classmethod
    def from_arrays(cls, initial, transition, emission, states=None, observations=None, actions=None,
                    rationalize=None):
        """initial (S,), transition (S,S) = P(s'|s) or (A,S,S) = P(s'|s,a), emission (S,A,O) =
        E(o|s,a); names default to "0", "1", ..."""
        import numpy as np
        init = np.asarray(initial, dtype=object)
        trans = np.asarray(transition, dtype=object)
        emis = np.asarray(emission, dtype=object)
        S = init.shape[0]
        if emis.ndim != 3 or emis.shape[0] != S:
            raise InputError("emission must have shape (S, A, O) with S = %d, not %s" % (S, emis.shape))
        A, O = emis.shape[1], emis.shape[2]
        states = [str(i) for i in range(S)] if states is None else list(states)
        actions = [str(i) for i in range(A)] if actions is None else list(actions)
        observations = [str(i) for i in range(O)] if observations is None else list(observations)
        if len(states) != S or len(actions) != A or len(observations) != O:
            raise InputError("the name lists must have %d states, %d actions and %d observations" % (S, A, O))

        def matrix(t):
            if t.shape != (S, S):
                raise InputError("a transition matrix must have shape (%d, %d), not %s" % (S, S, t.shape))
            return {states[s]: {states[u]: t[s, u] for u in range(S)} for s in range(S)}

        d = {"states": states, "observations": observations, "actions": actions,
             "initial": {states[s]: init[s] for s in range(S)},
             "emission": {states[s]: {actions[a]: {observations[o]: emis[s, a, o] for o in range(O)}
                                      for a in range(A)} for s in range(S)}}
        if trans.ndim == 3:
            if trans.shape[0] != A:
                raise InputError("transition of shape (A, S, S) needs A = %d, not %d" % (A, trans.shape[0]))
            d["transition_by_action"] = {actions[a]: matrix(trans[a]) for a in range(A)}
        else:
            d["transition"] = matrix(trans)
        return cls.from_dict(d, rationalize=rationalize, name="<arrays>")

    @classmethod
    def import_pomdp(cls, path, rationalize=None, normalize=False):
        """A Cassandra .pomdp file, mapped exactly (docs/import.md)."""
        tol = "" if rationalize is None else exact_text(Fraction(rationalize))
        return cls(_translate(_apx.import_pomdp, str(path), tol, bool(normalize)))

    @classmethod
    def import_drn(cls, path, rationalize=None, normalize=False):
        """A Storm DRN POMDP, mapped exactly (docs/import.md)."""
        tol = "" if rationalize is None else exact_text(Fraction(rationalize))
        return cls(_translate(_apx.import_drn, str(path), tol, bool(normalize)))

    states = property(lambda self: list(self._m.states))
    observations = property(lambda self: list(self._m.observations))
    actions = property(lambda self: list(self._m.actions))
    action_dependent = property(lambda self: self._m.action_dependent)

    def to_dict(self):
        """The apx-model/1 object, probabilities as exact strings."""
        return json.loads(self._m.to_json())


def memory_states(model, memory):
    """The memory states of memory K in apx's order (the rows of a policy array), each as its
    tuple of observation names, oldest first."""
    obs = model.observations
    return [tuple(obs[o] for o in h) for h in _translate(_apx.memory_states, model._m, int(memory))]


class Policy:
    """A finite-memory policy over the last K observations."""

    def __init__(self, native, model):
        self._p = native
        self._model = model

    @classmethod
    def load(cls, path, model):
        """An apx-policy/1 file for `model`; an error names the file, the JSON path and the fix."""
        return cls(_translate(_apx.load_policy, str(path), model._m), model)

    @classmethod
    def from_dict(cls, d, model, rationalize=None, name="<dict>"):
        """A dict in the apx-policy/1 shape for `model`; numbers as Fractions, ints, floats or strings."""
        tree = dict(d)
        tree.setdefault("format", "apx-policy/1")
        if "rows" in tree:
            tree["rows"] = [dict(r, values=_exact_tree(r.get("values", {}), rationalize)) for r in tree["rows"]]
        return cls(_translate(_apx.policy_from_json_text, json.dumps(tree), name, model._m), model)

    @classmethod
    def _from_array(cls, model, memory, values, kind, rationalize):
        import numpy as np
        rows = memory_states(model, memory)
        v = np.asarray(values, dtype=object)
        if v.shape != (len(rows), len(model.actions)):
            raise InputError("a memory-%d policy array has shape (%d memory states, %d actions), not %s; the memory "
                             "states' order is apx.memory_states(model, %d)"
                             % (memory, len(rows), len(model.actions), v.shape, memory))
        d = {"memory": int(memory), "parameterization": kind,
             "rows": [{"history": list(h), "values": {a: v[i, j] for j, a in enumerate(model.actions)}}
                      for i, h in enumerate(rows)]}
        return cls.from_dict(d, model, rationalize=rationalize, name="<array>")

    @classmethod
    def from_logits(cls, model, memory, logits, rationalize=None):
        """Softmax logits theta[q, a], rows in the order of memory_states(model, memory)."""
        return cls._from_array(model, memory, logits, "logits", rationalize)

    @classmethod
    def from_probabilities(cls, model, memory, probabilities, rationalize=None):
        """pi(a|q) rows (each summing to exactly 1), in the order of memory_states(model, memory)."""
        return cls._from_array(model, memory, probabilities, "probabilities", rationalize)

    memory = property(lambda self: self._p.memory)
    memory_states = property(lambda self: memory_states(self._model, self._p.memory))


class Enclosure:
    """[lower, upper] around the true value: certified unless arithmetic == "double".
    The endpoints are exact Fractions of the printed decimals (rounded outward)."""

    __slots__ = ("lower", "upper", "arithmetic", "lower_text", "upper_text", "precision")

    def __init__(self, d, arithmetic, precision=None):
        self.lower_text, self.upper_text = d["lower"], d["upper"]
        self.lower, self.upper = Fraction(d["lower"]), Fraction(d["upper"])
        self.arithmetic = arithmetic
        self.precision = precision  # the run's working bits, when known

    def mpf(self, prec=None):
        """(lower, upper) as mpmath.mpf at `prec` bits (default: the run's precision), rounded
        outward, so the pair still encloses the true value. Needs mpmath (python3-mpmath)."""
        import mpmath
        from mpmath import libmp
        bits = int(prec or self.precision or 128)
        if bits < 2:
            raise InputError("prec must be at least 2 bits, not %d" % bits)
        down = libmp.from_rational(self.lower.numerator, self.lower.denominator, bits, libmp.round_floor)
        up = libmp.from_rational(self.upper.numerator, self.upper.denominator, bits, libmp.round_ceiling)
        return mpmath.mp.make_mpf(down), mpmath.mp.make_mpf(up)  # make_mpf: no second rounding

    certified = property(lambda self: self.arithmetic != "double")
    mid = property(lambda self: float((self.lower + self.upper) / 2))
    width = property(lambda self: self.upper - self.lower)

    def __contains__(self, x):
        q = x if isinstance(x, Fraction) else Fraction(x)
        return self.lower <= q <= self.upper

    def __float__(self):
        return self.mid

    def __repr__(self):
        return "Enclosure([%s, %s], %s)" % (self.lower_text, self.upper_text, self.arithmetic)


class EnclosureArray:
    """Enclosures indexed like the policy's logits: .lower, .upper, .mid as NumPy arrays (lower
    and upper as object arrays of Fractions), and [i] the Enclosure at a flat or (q, a) index."""

    def __init__(self, items, shape, arithmetic, precision=None):
        import numpy as np
        self.items = [Enclosure(d, arithmetic, precision) for d in items]
        self.shape = shape
        self.lower = np.array([e.lower for e in self.items], dtype=object).reshape(shape)
        self.upper = np.array([e.upper for e in self.items], dtype=object).reshape(shape)
        self.mid = np.array([e.mid for e in self.items], dtype=float).reshape(shape)

    def __len__(self):
        return len(self.items)

    def __getitem__(self, index):
        import numpy as np
        if isinstance(index, tuple):
            index = int(np.ravel_multi_index(index, self.shape))
        return self.items[index]


class Result:
    """What apx.exact returns. .arithmetic ("exact", "interval" or "double") produced every number."""

    def __init__(self, d, policy):
        self.arithmetic = d["arithmetic"]
        self.mode = d["mode"]
        self.log_base = d["log_base"]
        self.horizon = d["horizon"]
        self.precision_bits = d["precision_bits"]
        self.sequences = int(d["sequences"])
        self.seconds = d["seconds"]
        self.notes = list(d.get("notes", []))  # what auto decided (mode, precision), one line each
        self.precision_choice = d.get("precision_choice")  # auto's first pass, when it made one
        bits = self.precision_bits
        self.entropy = Enclosure(d["entropy"], self.arithmetic, bits)
        q, a = policy._p.n_memory, policy._p.n_actions
        self.gradient = EnclosureArray(d["gradient"], (q, a), self.arithmetic, bits) if d["gradient"] else None
        self.hessian = EnclosureArray(d["hessian"], (q * a, q * a), self.arithmetic, bits) if d["hessian"] else None

    def __repr__(self):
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
                width=_d("exact", "width"), progress=None):
    """apx.exact's raw result (a dict of texts), for apx.exact and the cached fixture."""
    _pair(model, policy)
    return _translate(_apx.exact, model._m, policy._p, int(horizon), arithmetic, mode, bool(gradient), bool(hessian),
                      int(threads), 0 if precision is None else int(precision), str(log_base), float(max_work),
                      float(max_seconds), float(width), progress)


def exact(model, policy, horizon, arithmetic=_d("exact", "arithmetic"), mode=_d("exact", "mode"), gradient=True,
          hessian=_d("exact", "hessian"), threads=_d("exact", "threads"), precision=None, log_base=_d("exact", "log_base"),
          max_work=_d("exact", "max_work"), max_seconds=_d("exact", "max_seconds"), width=_d("exact", "width"),
          progress=None):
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
    Releases the GIL while it runs; Ctrl-C raises KeyboardInterrupt.
    progress(fraction, stage), if given, is called as the run advances (with the GIL; from the
    engine's threads); an exception raised in it stops the run and propagates."""
    return Result(_exact_dict(model, policy, horizon, arithmetic, mode, gradient, hessian, threads, precision, log_base,
                              max_work, max_seconds, width, progress), policy)


class Optimum:
    """What apx.optimize returns: .optimum (the Enclosure of min over all observation-based
    policies of H(S0 | Y_{0:T})), .arithmetic, .beliefs_per_step, .seconds, .ties, and .table,
    an optimal deterministic policy as {history (tuple of observation names): action name} over
    the histories it reaches."""

    def __init__(self, d):
        self.arithmetic = d["arithmetic"]
        self.optimum = Enclosure(d["optimum"], self.arithmetic)
        self.beliefs_per_step = list(d["beliefs_per_step"])
        self.seconds = d["seconds"]
        self.ties = d["ties"]
        self.notes = list(d.get("notes", []))  # what auto decided, one line each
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
    step back when a level grows more than the last; an exception raised in it stops the run."""
    return Optimum(_translate(_apx.optimize, model._m, int(horizon), arithmetic, int(precision), float(max_beliefs),
                              int(threads), str(log_base), float(max_seconds), progress))


def gridworld(rows=None, cols=None, obstacles=None, starts=None, goals=None, sensors=None, slip=None, detection=None,
              temperature=None, discount=None, stop=None, sweep_order=None, softmax_q="final-v", uniform_start=False,
              robot_lag=False):
    """The paper's grid world as `apx gridworld` builds it (docs/experiment.md), or a variant:
    every option left None is the paper's. Cells are (i, j) pairs. rows, cols: the grid (6 x 6);
    obstacles, goals: lists of cells; starts: [(cell, prior), ...], type 1 first, priors exact
    (Fraction, int, string; a float is its exact double) summing to 1; sensors: one list of cells
    per sensor; slip, detection: exact probabilities (1/10, 9/10); temperature, discount, stop:
    the robot's softmax temperature and value iteration's discount and stopping threshold
    (doubles: 0.01, 0.8, 0.01); sweep_order: the in-place sweep's cells (default the published
    code's). NOT the paper's model: softmax_q="last-sweep", uniform_start=True, robot_lag=True
    (the hypotheses of docs/experiment.md). Returns the Model."""
    def cells(v, what):
        if v is None:
            return None
        try:
            return [(int(i), int(j)) for i, j in v]
        except (TypeError, ValueError):
            raise InputError("%s: give a list of (i, j) cells, not %r" % (what, v)) from None

    if starts is not None:
        try:
            starts = [((int(c[0]), int(c[1])), exact_text(prior)) for c, prior in starts]
        except (TypeError, ValueError):
            raise InputError("starts: give [((i, j), prior), ...], not %r" % (starts,)) from None
    if sensors is not None:
        sensors = [cells(k, "sensors") for k in sensors]
    text = lambda x: None if x is None else exact_text(x)
    real = lambda x: None if x is None else float(x)
    model, _sweeps = _translate(_apx.gridworld, None if rows is None else int(rows), None if cols is None else int(cols),
                                cells(obstacles, "obstacles"), starts, cells(goals, "goals"), sensors, text(slip),
                                text(detection), real(temperature), real(discount), real(stop),
                                cells(sweep_order, "sweep_order"), str(softmax_q), bool(uniform_start), bool(robot_lag))
    return Model(model)


class Sampled:
    """What apx.sample returns: the paper's sampled estimator over M trajectories, in doubles,
    NOT certified (.arithmetic says so): .entropy and .entropy_se (its standard error), and
    .gradient and .gradient_se as NumPy arrays shaped like the policy's logits."""

    arithmetic = "sampled (double, not certified)"

    def __init__(self, d, policy):
        import numpy as np
        shape = (policy._p.n_memory, policy._p.n_actions)
        self.samples = d["samples"]
        self.entropy, self.entropy_se = d["entropy"], d["entropy_se"]
        self.gradient = np.array(d["gradient"], dtype=float).reshape(shape) if d["gradient"] else None
        self.gradient_se = np.array(d["gradient_se"], dtype=float).reshape(shape) if d["gradient_se"] else None

    def __repr__(self):
        return "apx.Sampled(H=%.6g +- %.2g, M=%d, not certified)" % (self.entropy, self.entropy_se, self.samples)


def sample(model, policy, horizon, samples=_d("sample", "samples"), seed=_d("sample", "seed"),
           threads=_d("sample", "threads"), gradient=True, log_base=_d("sample", "log_base")):
    """One batch of `apx sample`: the paper's estimate of H(S0|Y) and its gradient from M
    sampled trajectories (the seed's stream; identical for every thread count)."""
    _pair(model, policy)
    return Sampled(_translate(_apx.sample, model._m, policy._p, int(horizon), int(samples), int(seed), int(threads),
                              bool(gradient), str(log_base)), policy)


def train(model, horizon, memory=_d("train", "memory"), samples=_d("train", "samples"),
          iterations=_d("train", "iterations"), step=_d("train", "step"), seed=_d("train", "seed"), init="uniform01",
          gradient=_d("train", "gradient"), threads=_d("train", "threads"), log_base=_d("train", "log_base"),
          progress=None):
    """`apx train`: theta <- theta - step * grad from `init` ("uniform01", "zero", or an array of
    logits of shape (memory states, actions)), with the sampled (the paper's) or the exact
    gradient. progress(record) is called after every iteration with a dict (iteration, entropy,
    entropy_se, gradient_norm, seconds), e.g. to drive a tqdm bar; raising in it stops the run.
    Returns (policy, log): the final logits policy and the records."""
    import numpy as np
    _translate(_apx.check_option, "train", "memory", int(memory))
    structure = _apx.zero_logits_policy(model._m, int(memory))
    count = structure.n_memory * structure.n_actions
    if isinstance(init, str):
        if init == "uniform01":
            theta = list(_apx.initial_logits_uniform01(count, int(seed)))
        elif init == "zero":
            theta = [0.0] * count
        else:
            raise InputError('init must be "uniform01", "zero" or an array of logits, not %r' % (init,))
    else:
        theta = [float(x) for x in np.asarray(init, dtype=float).reshape(-1)]
    _, log, final = _translate(_apx.train, model._m, structure, theta, int(horizon), int(samples), int(iterations),
                               float(step), int(seed), int(threads), str(gradient), str(log_base), progress)
    return Policy(final, model), log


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

"""Exact inputs: rationals from Python numbers, models and policies."""
from fractions import Fraction
import json
import numbers

from . import _apx
from ._common import InputError, _translate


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

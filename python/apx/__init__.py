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
from . import _apx  # noqa: F401 (apx._apx: the compiled module)

__version__ = _apx.version  # the file VERSION's, as `apx --version` and the installed package's metadata
from ._common import InputError, TooLarge, _translate  # noqa: F401
from ._enclosures import Enclosure, EnclosureArray
from ._exact import CheckedValue, Result, ValuesCheck, _exact_dict, check_values, exact, posterior  # noqa: F401
from ._gridworld import gridworld
from ._models import Model, Policy, exact_text, memory_states
from ._optimum import Optimum, optimize
from ._sampling import Sampled, sample, train
from ._verify import Claim, verify

__all__ = ["Model", "Policy", "Enclosure", "EnclosureArray", "Result", "exact", "memory_states",
           "optimize", "Optimum", "gridworld", "sample", "Sampled", "train", "verify", "Claim", "posterior", "check_values", "ValuesCheck", "CheckedValue", "InputError", "TooLarge", "exact_text"]

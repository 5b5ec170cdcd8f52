"""Assertions for regression-testing another implementation against apx's certified values.

    from apx.testing import assert_entropy, assert_gradient
    assert_entropy(model, policy, 3, my_entropy, rtol=1e-12)
    assert_gradient(model, policy, 3, my_gradient, ulps=64)

A value passes when its distance to apx's enclosure (0 inside it) is at most
rtol * |value| + ulps * ulp(value). A failure lists the worst entries: where, your value, apx's
enclosure and the distance in ulps of your value. The pytest fixture `apx_certified` (the
plugin apx.pytest_plugin) caches certified results on disk, keyed by the inputs.
"""
from fractions import Fraction
import math

import apx


def _distance(value, enclosure):
    v = Fraction(value)
    if v < enclosure.lower:
        return enclosure.lower - v
    if v > enclosure.upper:
        return v - enclosure.upper
    return Fraction(0)


def _check(what, rows, rtol, ulps, arithmetic):
    """rows: (where, value, Enclosure); raises AssertionError with the worst entries."""
    scored = []
    for where, value, enc in rows:
        value = float(value)
        d = _distance(value, enc)
        allowed = Fraction(rtol) * abs(Fraction(value)) + Fraction(ulps) * Fraction(math.ulp(value))
        scored.append((float(d / Fraction(math.ulp(value))), d > allowed, where, value, enc))
    bad = [s for s in scored if s[1]]
    if not bad:
        return
    bad.sort(key=lambda s: -s[0])
    lines = ["%s: %d of %d entries outside apx's %s enclosures (allowed: rtol %g, %g ulps)"
             % (what, len(bad), len(rows), arithmetic, rtol, ulps),
             "%-28s %-24s %-50s %s" % ("where", "yours", "apx", "error (ulps of yours)")]
    for err, _, where, value, enc in bad[:10]:
        lines.append("%-28s %-24r [%s, %s] %.3g" % (where, value, enc.lower_text[:22], enc.upper_text[:22], err))
    if len(bad) > 10:
        lines.append("... and %d more" % (len(bad) - 10))
    raise AssertionError("\n".join(lines))


def assert_entropy(model, policy, horizon, value, rtol=0.0, ulps=0, **options):
    """Your H(S0 | Y_{0:horizon}) against apx's certified enclosure."""
    r = apx.exact(model, policy, horizon, gradient=False, **options)
    _check("H(S0|Y)", [("H", value, r.entropy)], rtol, ulps, r.arithmetic)
    return r


def assert_gradient(model, policy, horizon, values, rtol=0.0, ulps=0, **options):
    """Your gradient in the logits, an array of shape (memory states, actions) in the order of
    apx.memory_states (or flat), against apx's enclosures."""
    import numpy as np
    r = apx.exact(model, policy, horizon, gradient=True, **options)
    v = np.asarray(values, dtype=float).reshape(-1)
    if v.size != len(r.gradient):
        raise AssertionError("the gradient has %d entries (memory states x actions), yours %d"
                             % (len(r.gradient), v.size))
    states, actions = policy.memory_states, model.actions
    rows = [("theta[%s, %s]" % (list(states[k // len(actions)]), actions[k % len(actions)]), v[k], r.gradient[k])
            for k in range(v.size)]
    _check("grad H", rows, rtol, ulps, r.arithmetic)
    return r

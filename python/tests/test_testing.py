"""apx.testing: true values pass, wrong ones fail with a table of the worst entries; the cached
fixture computes once."""
from fractions import Fraction
import pathlib

import numpy as np
import pytest

import apx
from apx.testing import assert_entropy, assert_gradient

MODELS = pathlib.Path(__file__).resolve().parents[2] / "models"


@pytest.fixture
def memory2():
    m = apx.Model.load(MODELS / "memory2.json")
    return m, apx.Policy.load(MODELS / "memory2-logits.json", m)


def test_assert_entropy(memory2):
    m, p = memory2
    h = apx.exact(m, p, 3, gradient=False).entropy
    assert_entropy(m, p, 3, h.mid, ulps=1)  # the nearest double is within an ulp
    with pytest.raises(AssertionError, match="outside apx's interval enclosures"):
        assert_entropy(m, p, 3, h.mid * (1 + 1e-9))
    assert_entropy(m, p, 3, h.mid * (1 + 1e-9), rtol=1e-8)


def test_assert_gradient_names_the_worst_entry(memory2):
    m, p = memory2
    g = apx.exact(m, p, 3).gradient.mid
    assert_gradient(m, p, 3, g, ulps=2)
    wrong = g.copy()
    wrong[1, 0] += 1e-6
    wrong[0, 1] += 1e-9
    with pytest.raises(AssertionError) as e:
        assert_gradient(m, p, 3, wrong, ulps=2)
    text = str(e.value)
    assert "2 of %d entries" % g.size in text
    first, second = text.splitlines()[2], text.splitlines()[3]
    assert "theta[['0'], %s]" % m.actions[0] in first      # the worst entry first
    assert "theta[[], %s]" % m.actions[1] in second
    with pytest.raises(AssertionError, match="entries"):
        assert_gradient(m, p, 3, g[:1], ulps=2)


def test_the_fixture_caches(apx_certified, memory2):
    m, p = memory2
    a = apx_certified(m, p, 2, mode="tree")
    b = apx_certified(m, p, 2, mode="tree")
    assert apx_certified.hits >= 1
    assert (a.entropy.lower, a.entropy.upper) == (b.entropy.lower, b.entropy.upper)
    direct = apx.exact(m, p, 2, mode="tree")
    assert (direct.entropy.lower_text, direct.entropy.upper_text) == (a.entropy.lower_text, a.entropy.upper_text)

"""python/examples/: numpy_estimator.py, an independent NumPy implementation of the paper's
sampled estimator, unbiased for apx's certified H and gradient (z-tests at the 99.9% level,
Bonferroni over the coordinates, fixed seeds), and a biased variant is caught; exact_training.py,
gradient descent with the certified gradient, above the certified optimum."""
import pathlib
import statistics
import sys

import numpy as np
import pytest

import apx

ROOT = pathlib.Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "python" / "examples"))
import numpy_estimator  # noqa: E402
import exact_training  # noqa: E402


def z_limit(n):
    return statistics.NormalDist().inv_cdf(1 - 0.001 / (2 * n))


def check_unbiased(h, h_se, g, g_se, exact):
    n = g.size + 1
    assert abs(h - exact.entropy.mid) / h_se < z_limit(n)
    live = g_se > 0
    assert (np.abs(g - exact.gradient.mid)[live] / g_se[live]).max() < z_limit(n)
    assert np.all(np.abs(g - exact.gradient.mid)[~live] < 1e-12)


def test_the_numpy_estimator_is_unbiased_for_the_certified_values():
    # a policy file (the paper's class)
    check_unbiased(*numpy_estimator.main(ROOT / "models" / "memory2.json", ROOT / "models" / "memory2-logits.json", 3))
    # a general POMDP (tiger, imported) with random float logits, taken as their exact doubles
    m = apx.Model.load(ROOT / "models" / "tiger.json")
    theta = np.random.default_rng(3).uniform(-1, 1, size=(len(apx.memory_states(m, 1)), len(m.actions)))
    estimate = numpy_estimator.estimate(m, theta, 1, 3, 20000, 5)
    check_unbiased(*estimate, apx.exact(m, apx.Policy.from_logits(m, 1, theta), 3))


def test_a_biased_estimator_is_caught():
    # the entropy in nats where apx's is in bits: off by the factor ln 2
    m = apx.Model.load(ROOT / "models" / "memory2.json")
    h, h_se, g, g_se, exact = numpy_estimator.main(ROOT / "models" / "memory2.json",
                                                   ROOT / "models" / "memory2-logits.json", 3)
    assert abs(h * np.log(2) - exact.entropy.mid) / h_se > z_limit(g.size + 1)



def test_exact_descent_goes_down_and_stays_above_the_certified_optimum(tmp_path, capsys):
    m = apx.Model.load(ROOT / "models" / "memory2.json")
    records, optimum = exact_training.descend(m, 3, memory=1, iterations=8)
    h = [r["entropy"] for r in records]
    assert all(b.upper < a.lower for a, b in zip(h, h[1:]))  # each step lowers the certified H
    assert all(e.upper >= optimum.optimum.lower for e in h)  # no finite-memory policy beats the optimum
    assert h[-1].lower - optimum.optimum.upper > 0  # eight steps do not reach it on this model
    pytest.importorskip("matplotlib")
    out = tmp_path / "descent.png"
    exact_training.main([str(ROOT / "models" / "memory2.json"), "3", "--iterations", "2", "--plot", str(out)])
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert "wrote" in capsys.readouterr().out

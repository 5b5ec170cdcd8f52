"""The paper's sampled estimator and its policy gradient."""
from . import _apx
from ._common import InputError, _d, _translate
from ._exact import _pair
from ._models import Policy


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

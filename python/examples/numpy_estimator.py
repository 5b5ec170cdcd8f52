"""The paper's sampled estimator, written independently in NumPy (vectorised over the M
trajectories), and checked against apx's certified gradient.

    /usr/bin/python3 python/examples/numpy_estimator.py models/memory2.json models/memory2-logits.json 3

grad_hat H = (1/M) sum_k H(S0 | Y = y_k) grad log P_theta(y_k), with grad log P_theta(y) the sum
over steps of e_a - pi(.|q) in the row of the memory state q (the softmax's score), and
H(S0 | Y = y) from the exact-in-doubles forward filter over (s0, s_t) pairs.
"""
from fractions import Fraction
import json
import sys

import numpy as np

import apx


def model_arrays(model):
    """initial (S,), transition (A,S,S) = P(s'|s,a), emission (S,A,O) = E(o|s,a), as floats."""
    d = model.to_dict()
    S, A, O = d["states"], d["actions"], d["observations"]
    val = lambda x: float(Fraction(x))  # the exact strings, read through Fraction
    init = np.array([val(d["initial"].get(s, "0")) for s in S])
    def matrix(t):
        return np.array([[val(t.get(s, {}).get(u, "0")) for u in S] for s in S])
    if "transition_by_action" in d:
        trans = np.stack([matrix(d["transition_by_action"][a]) for a in A])
    else:
        trans = np.stack([matrix(d["transition"])] * len(A))
    emis = np.array([[[val(d["emission"][s][a].get(o, "0")) for o in O] for a in A] for s in S])
    return init, trans, emis


def memory_table(model, memory):
    """The memory states in apx's order and next[q, o]: the last K observations after o."""
    obs = model.observations
    states = apx.memory_states(model, memory)
    index = {h: i for i, h in enumerate(states)}
    nxt = np.array([[index[(h + (obs[o],))[-memory:] if memory else ()] for o in range(len(obs))] for h in states])
    return states, nxt


def estimate(model, logits, memory, horizon, samples, seed):
    """The estimate of H and of its gradient (memory states x actions), with standard errors."""
    init, trans, emis = model_arrays(model)
    S, A, O = emis.shape
    _, nxt = memory_table(model, memory)
    theta = np.asarray(logits, dtype=float)
    pi = np.exp(theta - theta.max(axis=1, keepdims=True))
    pi /= pi.sum(axis=1, keepdims=True)
    rng = np.random.default_rng(seed)
    M = samples
    s = rng.choice(S, size=M, p=init)
    alpha = np.zeros((M, S, S))  # P(s0, s_t, o_{0:t-1} | a_{0:t-1}) per trajectory
    alpha[np.arange(M), :, :] = np.diag(init)
    q = np.zeros(M, dtype=int)
    score = np.zeros((M,) + theta.shape)
    rows = np.arange(M)
    for t in range(horizon + 1):
        u = rng.random(M)
        a = (u[:, None] > np.cumsum(pi[q], axis=1)).sum(axis=1).clip(max=A - 1)
        score[rows, q] -= pi[q]
        score[rows, q, a] += 1
        uo = rng.random(M)
        o = (uo[:, None] > np.cumsum(emis[s, a], axis=1)).sum(axis=1).clip(max=O - 1)
        alpha *= emis[:, a, o].T[:, None, :]  # E(o | s_t, a) on the s_t axis
        if t < horizon:
            alpha = np.einsum("mxs,msu->mxu", alpha, trans[a])
            us = rng.random(M)
            s = (us[:, None] > np.cumsum(trans[a, s], axis=1)).sum(axis=1).clip(max=S - 1)
            alpha /= alpha.sum(axis=(1, 2), keepdims=True)  # scale only: the posterior is a ratio
        q = nxt[q, o]
    post = alpha.sum(axis=2)
    post /= post.sum(axis=1, keepdims=True)
    with np.errstate(divide="ignore", invalid="ignore"):
        h = -np.where(post > 0, post * np.log2(post), 0.0).sum(axis=1)
    g = h[:, None, None] * score
    return h.mean(), h.std(ddof=1) / np.sqrt(M), g.mean(axis=0), g.std(axis=0, ddof=1) / np.sqrt(M)


def main(model_file, policy_file, horizon, samples=20000, seed=1):
    """A logits policy file: the estimate beside apx's certified values."""
    m = apx.Model.load(model_file)
    p = apx.Policy.load(policy_file, m)
    with open(policy_file) as f:
        rows = json.load(f)
    if rows.get("parameterization") != "logits":
        raise SystemExit("this example reads a logits policy")
    memory = rows["memory"]
    states, _ = memory_table(m, memory)
    theta = np.zeros((len(states), len(m.actions)))
    for r in rows.get("rows", []):
        for a, v in r["values"].items():
            theta[states.index(tuple(r["history"])), m.actions.index(a)] = float(Fraction(v))
    h, h_se, g, g_se = estimate(m, theta, memory, horizon, samples, seed)
    exact = apx.exact(m, p, horizon)
    z = np.abs(g - exact.gradient.mid) / np.where(g_se > 0, g_se, np.inf)
    print("H: sampled %.6f +- %.6f (double, not certified); apx %r" % (h, h_se, exact.entropy))
    print("gradient: largest |z| %.2f over %d logits" % (z.max(), z.size))
    return h, h_se, g, g_se, exact


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2], int(sys.argv[3]))

"""Gradient descent on a finite-memory softmax policy with apx's certified gradient (no
sampling), measured against the certified optimum over every observation-based policy; plots
the descent with matplotlib when it is installed (Debian: python3-matplotlib).

    /usr/bin/python3 python/examples/exact_training.py models/memory2.json 3 --memory 1 --plot /tmp/descent.png

Each step is theta <- theta - step * grad H(theta), grad H the midpoint of apx's enclosure, so the
iterates are doubles; every H printed is a certified enclosure for the policy of that iterate.
Every finite-memory policy is observation-based, so each H is at least the optimum: the last
column is the certified gap, the price of the softmax class and of stopping early.
"""
import argparse

import numpy as np

import apx


def descend(model, horizon, memory=1, iterations=30, step=2.0, seed=1, progress=None):
    """Returns (records, optimum): one dict per iterate (iteration, theta, entropy Enclosure,
    gradient norm) and apx.optimize's Optimum."""
    shape = (len(apx.memory_states(model, memory)), len(model.actions))
    theta = np.random.default_rng(seed).uniform(0, 1, size=shape)
    records = []
    for i in range(iterations + 1):
        r = apx.exact(model, apx.Policy.from_logits(model, memory, theta), horizon)
        g = r.gradient.mid
        records.append({"iteration": i, "theta": theta.copy(), "entropy": r.entropy, "gradient_norm": float(np.linalg.norm(g))})
        if progress:
            progress(records[-1])
        theta = theta - step * g
    return records, apx.optimize(model, horizon)


def plot(records, optimum, path):
    """H per iteration (the enclosures are far narrower than the line) and the optimum."""
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        print("matplotlib is not installed (Debian: python3-matplotlib): no plot written")
        return False
    fig, ax = plt.subplots(figsize=(7, 4))
    ax.plot([r["iteration"] for r in records], [r["entropy"].mid for r in records], marker=".",
            label="H(S0|Y) of the iterate (certified enclosure)")
    ax.axhline(optimum.optimum.mid, color="k", linestyle="--", label="optimum over all policies (certified)")
    ax.set_xlabel("iteration")
    ax.set_ylabel("H(S0 | Y)  [bits]")
    ax.legend()
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)
    return True


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("model")
    ap.add_argument("horizon", type=int)
    ap.add_argument("--memory", type=int, default=1)
    ap.add_argument("--iterations", type=int, default=30)
    ap.add_argument("--step", type=float, default=2.0)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--plot", help="write the descent here (PNG, SVG or PDF by the name)")
    a = ap.parse_args(argv)
    model = apx.Model.load(a.model)
    records, optimum = descend(model, a.horizon, a.memory, a.iterations, a.step, a.seed)
    print("optimum over all policies: [%s, %s] (%s, certified)" % (optimum.optimum.lower_text,
                                                                   optimum.optimum.upper_text, optimum.arithmetic))
    # a positive decimal cut short is still a lower bound; the width says how tight the enclosure is
    print("%5s  %-22s  %-9s  %-10s  %s" % ("iter", "H >= (certified)", "width", "|grad|", "gap to the optimum >="))
    for r in records:
        h = r["entropy"]
        print("%5d  %-22s  %-9.1e  %-10.3g  %.3g" % (r["iteration"], h.lower_text[:20], float(h.width),
                                                     r["gradient_norm"], float(h.lower - optimum.optimum.upper)))
    if a.plot and plot(records, optimum, a.plot):
        print("wrote", a.plot)
    return records, optimum


if __name__ == "__main__":
    main()

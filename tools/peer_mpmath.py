#!/usr/bin/env python3
"""A brute-force peer for `apx bench --peer`: H(S0 | Y_{0:T}), its gradient and Hessian in the
softmax logits, by enumerating every sequence y = (a_{0:T}, o_{0:T}) in mpmath at a fixed number
of digits (40 by default; gmpy2 is mpmath's backend when python3-gmpy2 is installed).

It shares no code with apx: it reads the apx-model/1 and apx-policy/1 files itself (numbers as
exact fractions, then rounded once to the working precision) and walks the tree of sequences
depth first, carrying P(s0, o_{0:t} | a_{0:t}) per initial state. At each leaf it adds
    H      = - sum_y w(y) g(y),            g(y) = sum_s0 p(s0, y) log2 p(s0 | y),
    grad H = - sum_y w(y) g(y) s(y),       s(y) = grad log w(y) = sum_t (e_{q_t a_t} - pi(.|q_t)),
    Hess H = - sum_y w(y) g(y) (s s^T + grad^2 log w),
with w(y) = prod_t pi(a_t | q_t) the policy's weight (the score identity: p(s0 | y) does not depend
on the logits). The numbers are plain mpmath floats: not certified; apx bench checks that they
lie within apx's certified enclosures, widened by a relative 1e-30 (40 digits, a few thousand
roundings per entry).

Prints one JSON object: digits, sequences, seconds, entropy, gradient and hessian (lists of
{"history", "action", ...("row", "col"), "value"} as decimal strings).
"""
import argparse
import itertools
import json
import sys
import time
from fractions import Fraction

import mpmath


def read_json(path):
    with open(path, encoding="utf-8") as f:
        # Numbers stay strings: nothing passes through binary floating point.
        return json.load(f, parse_float=str, parse_int=str)


def to_mpf(value):
    q = Fraction(str(value))
    return mpmath.mpf(q.numerator) / q.denominator


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("model")
    ap.add_argument("policy")
    ap.add_argument("--horizon", type=int, required=True)
    ap.add_argument("--digits", type=int, default=40)
    ap.add_argument("--no-hessian", action="store_true")
    args = ap.parse_args()
    mpmath.mp.dps = args.digits
    model, policy = read_json(args.model), read_json(args.policy)
    if "transition" not in model:
        sys.exit(f"peer_mpmath: {args.model}: only models with a plain 'transition' are supported")
    states, observations, actions = model["states"], model["observations"], model["actions"]
    S, O, A = len(states), len(observations), len(actions)
    sidx = {s: i for i, s in enumerate(states)}
    oidx = {o: i for i, o in enumerate(observations)}
    aidx = {a: i for i, a in enumerate(actions)}
    zero = mpmath.mpf(0)
    trans = [[zero] * S for _ in range(S)]
    for s, row in model["transition"].items():
        for s2, v in row.items():
            trans[sidx[s]][sidx[s2]] = to_mpf(v)
    emis = [[[zero] * O for _ in range(A)] for _ in range(S)]
    for s, by_a in model["emission"].items():
        for a, row in by_a.items():
            for o, v in row.items():
                emis[sidx[s]][aidx[a]][oidx[o]] = to_mpf(v)
    support = [(sidx[s], to_mpf(v)) for s, v in model["initial"].items() if Fraction(str(v)) != 0]

    K = int(policy["memory"])
    logits = policy["parameterization"] == "logits"
    memories = [()]
    for k in range(1, K + 1):
        memories += list(itertools.product(range(O), repeat=k))
    midx = {m: i for i, m in enumerate(memories)}
    rows = {tuple(oidx[o] for o in r["history"]): r["values"] for r in policy.get("rows", [])}
    pi = []
    for m in memories:
        values = rows.get(m)
        if logits:
            theta = [to_mpf(values.get(a, "0")) if values else zero for a in actions]
            e = [mpmath.exp(t) for t in theta]
            total = mpmath.fsum(e)
            pi.append([x / total for x in e])
        else:
            pi.append([to_mpf(values.get(a, "0")) for a in actions] if values else [mpmath.mpf(1) / A] * A)
    n = len(memories) * A
    want_hessian = not args.no_hessian

    start = time.perf_counter()
    H = zero
    grad = [zero] * n
    hess = [[zero] * n for _ in range(n)] if want_hessian else None
    sequences = 0
    log2 = mpmath.log(2)

    def leaf(p, w, visits):
        nonlocal H, sequences
        py = mpmath.fsum(p)
        if py == 0:
            return
        sequences += 1
        g = mpmath.fsum(x * mpmath.log(x / py) for x in p if x != 0) / log2
        c = -w * g
        H += c
        score = [zero] * n
        for q in visits:
            for a in range(A):
                score[midx[q] * A + a] -= pi[midx[q]][a]
        for q, a in visits_actions(visits):
            score[midx[q] * A + a] += 1
        for i in range(n):
            grad[i] += c * score[i]
        if want_hessian:
            for i in range(n):
                ci = c * score[i]
                if ci != 0:
                    row = hess[i]
                    for j in range(n):
                        row[j] += ci * score[j]
            for q in visits:
                base, pq = midx[q] * A, pi[midx[q]]
                for a in range(A):
                    for b in range(A):
                        hess[base + a][base + b] -= c * (pq[a] * ((1 if a == b else 0) - pq[b]))

    taken = []

    def visits_actions(visits):
        return zip(visits, taken)

    def walk(t, p, w, q, visits):
        # p[s0][s]: P(s0, o_{0:t-1}, s_t = s | a_{0:t-1}) before step t's emission.
        for a in range(A):
            pa = pi[midx[q]][a]
            if pa == 0:
                continue
            for o in range(O):
                emitted = [[row[s] * emis[s][a][o] for s in range(S)] for row in p]
                if all(x == 0 for row in emitted for x in row):
                    continue
                taken.append(a)
                nq = (q + (o,))[-K:] if K > 0 else ()
                if t == args.horizon:
                    leaf([mpmath.fsum(row) for row in emitted], w * pa, visits + [q])
                else:
                    moved = [[mpmath.fsum(row[s] * trans[s][s2] for s in range(S)) for s2 in range(S)] for row in emitted]
                    walk(t + 1, moved, w * pa, nq, visits + [q])
                taken.pop()

    p0 = []
    for s0, mass in support:
        row = [zero] * S
        row[s0] = mass
        p0.append(row)
    walk(0, p0, mpmath.mpf(1), (), [])
    seconds = time.perf_counter() - start

    def key(i):
        m, a = divmod(i, A)
        return {"history": [observations[o] for o in memories[m]], "action": actions[a]}

    out = {
        "digits": args.digits,
        "backend": mpmath.libmp.BACKEND,
        "sequences": sequences,
        "seconds": seconds,
        "entropy": mpmath.nstr(H, args.digits),
        "gradient": [dict(key(i), value=mpmath.nstr(grad[i], args.digits)) for i in range(n)],
    }
    if want_hessian:
        out["hessian"] = [{"row": key(i), "col": key(j), "value": mpmath.nstr(hess[i][j], args.digits)}
                          for i in range(n) for j in range(n)]
    print(json.dumps(out))


if __name__ == "__main__":
    main()

"""What the grid world's long run can still reveal (docs/horizon.md, "Where the gap stays wide").

Under the published final policy, once the sensor queries' memory reads (n, n) the robot at a
goal is seen only when it leaves it. This prints, for each goal, the law of the first detection's
sensor and the expected number of steps until it: the absorbing chain of quiet steps
(observation n) solved in doubles. UNCERTIFIED doubles: an analysis of where the interval of
`apx exact --horizon inf` stays wide, not a bound.

  /usr/bin/python3 tools/gridworld-events.py [MODEL [POLICY]]
"""
import json
import sys
from fractions import Fraction

import numpy as np

model = json.load(open(sys.argv[1] if len(sys.argv) > 1 else "models/gridworld.json"))
policy = json.load(open(sys.argv[2] if len(sys.argv) > 2 else "../shared/data/published-final-policy.json"))
S, A, O = model["states"], model["actions"], model["observations"]
index = {s: i for i, s in enumerate(S)}
P = np.zeros((len(S), len(S)))
for s, row in model["transition"].items():
    for t, v in row.items():
        P[index[s], index[t]] = float(Fraction(v))
E = np.zeros((len(S), len(A), len(O)))
for s, by_action in model["emission"].items():
    for a, row in by_action.items():
        for o, v in row.items():
            E[index[s], A.index(a), O.index(o)] = float(Fraction(v))
logits = {tuple(r["history"]): np.array([float(r["values"][a]) for a in A]) for r in policy["rows"]}
quiet_history = ("n",) * policy["memory"]
z = np.exp(logits[quiet_history] - logits[quiet_history].max())
pi = z / z.sum()
n = O.index("n")
# quiet step: every query answered n; absorbed at the first detection (sensor a sees the robot)
Q = np.array([sum(pi[a] * E[s, a, n] for a in range(len(A))) * P[s] for s in range(len(S))])
R = np.array([[pi[a] * E[s, a, O.index(A[a])] if A[a] in O else 0.0 for a in range(len(A))] for s in range(len(S))])
first = np.linalg.solve(np.eye(len(S)) - Q, R)
steps = np.linalg.solve(np.eye(len(S)) - Q, np.ones(len(S)))
print("uncertified doubles; the sensor queries' memory", quiet_history, "asks", dict(zip(A, pi.round(4))))
for goal in model["metadata"]["goals"]:
    law = ", ".join(f"sensor {a} {p:.4f}" for a, p in zip(A, first[index[goal]]) if p > 5e-5)
    print(f"from {goal}: first detection {law}; expected steps until it {steps[index[goal]]:.3g}")

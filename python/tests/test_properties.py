"""Property tests (hypothesis): any small model built from arrays gives, through Python, the
digits the CLI prints for the same model written as a file."""
from fractions import Fraction
import json
import pathlib
import subprocess

import numpy as np
from hypothesis import given, settings, strategies as st

import apx

CLI = pathlib.Path(__file__).resolve().parents[2] / "build" / "apx"


@st.composite
def models(draw):
    S, A, O = draw(st.integers(1, 3)), draw(st.integers(1, 2)), draw(st.integers(1, 3))
    general = draw(st.booleans())
    def row(n):
        k = draw(st.lists(st.integers(0, 4), min_size=n, max_size=n))
        k[draw(st.integers(0, n - 1))] += 1
        return [Fraction(x, sum(k)) for x in k]
    init = np.array(row(S), dtype=object)
    trans = np.array([[row(S) for _ in range(S)] for _ in range(A if general else 1)], dtype=object)
    emis = np.array([[row(O) for _ in range(A)] for _ in range(S)], dtype=object)
    theta = np.array([[Fraction(draw(st.integers(-8, 8)), 4) for _ in range(A)] for _ in range(1 + O)], dtype=object)
    return init, trans if general else trans[0], emis, theta, draw(st.integers(0, 3))


@settings(max_examples=25, deadline=None)
@given(models())
def test_arrays_through_python_equal_the_cli_on_the_file(tmp_path_factory, case):
    init, trans, emis, theta, T = case
    m = apx.Model.from_arrays(init, trans, emis)
    p = apx.Policy.from_logits(m, 1, theta)
    r = apx.exact(m, p, T, arithmetic="interval", mode="tree")
    d = tmp_path_factory.mktemp("case")
    (d / "m.json").write_text(json.dumps(m.to_dict()))
    (d / "p.json").write_text(json.dumps({"format": "apx-policy/1", "memory": 1, "parameterization": "logits",
                                          "rows": [{"history": list(h), "values": {a: str(theta[i, j])
                                                                                   for j, a in enumerate(m.actions)}}
                                                   for i, h in enumerate(p.memory_states)]}))
    out = subprocess.run([str(CLI), "exact", str(d / "m.json"), str(d / "p.json"), "--horizon", str(T), "--json",
                          "--arithmetic", "interval", "--precision", "128", "--mode", "tree", "--threads", "1"],
                         check=True, capture_output=True, text=True).stdout
    c = json.loads(out)
    assert (r.entropy.lower_text, r.entropy.upper_text) == (c["entropy"]["lower"], c["entropy"]["upper"])
    assert [e.upper_text for e in r.gradient.items] == [g["upper"] for g in c["gradient"]]

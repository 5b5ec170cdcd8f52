"""The Python package against the CLI (the same numbers to the last digit), its exact input
paths, its exceptions, the GIL and Ctrl-C."""
from fractions import Fraction
import json
import math
import os
import pathlib
import signal
import subprocess
import sys
import threading
import time

import numpy as np
import pytest

import apx

ROOT = pathlib.Path(__file__).resolve().parents[2]
MODELS = ROOT / "models"
CLI = ROOT / "build" / "apx"


def cli_json(model, policy, horizon, *extra):
    out = subprocess.run([str(CLI), "exact", str(model), str(policy), "--horizon", str(horizon), "--json",
                          "--threads", "1", *extra], check=True, capture_output=True, text=True).stdout
    return json.loads(out)


def test_exact_matches_the_cli_to_the_last_digit():
    for model, policy, extra in [("memory2.json", "memory2-policy.json", ["--hessian"]),
                                 ("memory2.json", "memory2-logits.json", []),
                                 ("tiger.json", "tiger-policy.json", [])]:
        m = apx.Model.load(MODELS / model)
        p = apx.Policy.load(MODELS / policy, m)
        r = apx.exact(m, p, horizon=3, hessian="--hessian" in extra, mode="tree")
        c = cli_json(MODELS / model, MODELS / policy, 3, "--mode", "tree", *extra)
        assert (r.arithmetic, r.precision_bits) == (c["arithmetic"], c["precision_bits"])  # auto chose alike
        assert (r.precision_choice is None) == ("precision_choice" not in c)
        assert (r.entropy.lower_text, r.entropy.upper_text) == (c["entropy"]["lower"], c["entropy"]["upper"])
        assert [(e.lower_text, e.upper_text) for e in r.gradient.items] == \
            [(g["lower"], g["upper"]) for g in c["gradient"]]
        if r.hessian is not None:  # the CLI leaves exact zeros out
            index = {(tuple(h), a): i * len(m.actions) + j for i, h in enumerate(p.memory_states)
                     for j, a in enumerate(m.actions)}
            D = len(index)
            given = {index[(tuple(e["row"]["history"]), e["row"]["action"])] * D +
                     index[(tuple(e["col"]["history"]), e["col"]["action"])]: (e["lower"], e["upper"])
                     for e in c["hessian"]}
            for k, e in enumerate(r.hessian.items):
                assert (e.lower_text, e.upper_text) == given.get(k, ("0", "0"))
        assert r.entropy.certified and (r.entropy.lower + r.entropy.upper) / 2 in r.entropy
        assert r.entropy.upper + Fraction(1, 10**50) not in r.entropy  # `in` is exact, not approximate
        assert r.gradient.mid.shape == (p._p.n_memory, len(m.actions))


def test_the_infinite_horizon_is_bounded_as_the_cli_bounds_it():
    m = apx.Model.load(MODELS / "reset-erasure.json")
    p = apx.Policy.load(MODELS / "reset-erasure-policy.json", m)
    r = apx.exact(m, p, math.inf, gap=1e-7)
    assert r.horizon == math.inf and r.mode == "bounds" and r.sequences is None and r.gradient is None
    assert r.entropy.lower <= Fraction(1, 7) <= r.entropy.upper  # the closed-form limit
    b = r.horizon_bounds
    assert b["stopped_by"] == "gap" and b["gap"] <= 1e-7 and len(b["level_lower"]) == b["depth"] + 1
    c = cli_json(MODELS / "reset-erasure.json", MODELS / "reset-erasure-policy.json", "inf", "--gap", "1e-7")
    assert (c["entropy"]["lower"], c["entropy"]["upper"]) == (r.entropy.lower_text, r.entropy.upper_text)
    assert "bounds, not exact" in repr(r)
    # a finite horizon that fits is computed as before
    assert apx.exact(m, p, 3).horizon_bounds is None
    o = apx.optimize(m, math.inf)
    assert o.bounded_from is not None and o.bounded_from >= 8
    assert o.optimum.lower <= Fraction(1, 7) <= o.optimum.upper  # one action: the policy's limit
    assert apx.optimize(m, 3).bounded_from is None


def test_arrays_and_dicts_give_the_model_of_the_file(tmp_path):
    rng = np.random.default_rng(7)
    S, A, O = 3, 2, 2
    def rows(shape):
        k = rng.integers(0, 4, size=shape)
        k[..., 0] += 1  # every row keeps a positive entry
        return np.vectorize(Fraction, otypes=[object])(k) / k.sum(axis=-1, keepdims=True)
    init, trans, emis = rows((S,)), rows((A, S, S)), rows((S, A, O))
    m = apx.Model.from_arrays(init, trans, emis, actions=["l", "r"])
    assert m.action_dependent
    path = tmp_path / "m.json"
    path.write_text(json.dumps(m.to_dict()))
    logits = np.array([[Fraction(1, 2), -1], [0, Fraction(3, 4)], [2, 0]], dtype=object)
    p = apx.Policy.from_logits(m, 1, logits)
    assert p.memory_states == [(), ("0",), ("1",)]
    ppath = tmp_path / "p.json"
    ppath.write_text(json.dumps({"format": "apx-policy/1", "memory": 1, "parameterization": "logits",
                                 "rows": [{"history": list(h), "values": {a: str(logits[i, j]) for j, a in
                                                                          enumerate(["l", "r"])}}
                                          for i, h in enumerate(p.memory_states)]}))
    r = apx.exact(m, p, horizon=3, mode="tree")
    c = cli_json(path, ppath, 3, "--mode", "tree")
    assert (r.entropy.lower_text, r.entropy.upper_text) == (c["entropy"]["lower"], c["entropy"]["upper"])
    assert [e.lower_text for e in r.gradient.items] == [g["lower"] for g in c["gradient"]]
    # a dict in the apx-model/1 shape, numbers as Fractions, gives the same model
    m2 = apx.Model.from_dict(m.to_dict())
    assert m2.to_dict() == m.to_dict()


def test_floats_are_exact_doubles_unless_rationalized():
    base = {"states": ["a", "b"], "observations": ["x"], "actions": ["go"],
            "transition": {"a": {"a": 1}, "b": {"b": 1}},
            "emission": {"a": {"go": {"x": 1}}, "b": {"go": {"x": 1}}}}
    # 0.1 and 0.9 as doubles do not sum to exactly 1
    assert Fraction(0.1) + Fraction(0.9) != 1
    with pytest.raises(apx.InputError, match="initial"):
        apx.Model.from_dict(dict(base, initial={"a": 0.1, "b": 0.9}))
    m = apx.Model.from_dict(dict(base, initial={"a": 0.1, "b": 0.9}), rationalize=1e-12)
    assert m.to_dict()["initial"] == {"a": "1/10", "b": "9/10"}
    m = apx.Model.from_dict(dict(base, initial={"a": Fraction(1, 10), "b": "0.9"}))
    assert m.to_dict()["initial"] == {"a": "1/10", "b": "9/10"}
    assert apx.exact_text(0.5) == "1/2" and apx.exact_text(0.1) == "%d/%d" % Fraction(0.1).as_integer_ratio()


def test_exceptions():
    m = apx.Model.load(MODELS / "memory2.json")
    p = apx.Policy.load(MODELS / "memory2-policy.json", m)
    with pytest.raises(apx.InputError, match="cannot open"):
        apx.Model.load(MODELS / "missing.json")
    assert issubclass(apx.InputError, ValueError)
    with pytest.raises(apx.InputError, match="transition/a"):
        apx.Model.from_dict({"states": ["a"], "observations": ["x"], "actions": ["go"], "initial": {"a": 1},
                             "transition": {"a": {"a": "9/10"}}, "emission": {"a": {"go": {"x": 1}}}})
    with pytest.raises(apx.InputError, match="shape"):
        apx.Policy.from_logits(m, 1, np.zeros((2, 2)))
    with pytest.raises(apx.TooLarge, match="max_work"):
        apx.exact(m, p, horizon=8, mode="tree", max_work=100)
    with pytest.raises(apx.InputError, match="arithmetic"):
        apx.exact(m, p, horizon=1, arithmetic="fast")
    # the CLI's refusal of an exact induction past its belief budget (optimize_auto: a count)
    with pytest.raises(apx.TooLarge, match="distinct beliefs"):
        apx.optimize(apx.Model.load(MODELS / "concert.json"), 19, arithmetic="exact", max_beliefs=100)
    with pytest.raises(apx.InputError, match="line 25"):
        apx.Model.import_pomdp(ROOT.parent / "shared" / "data" / "pomdp" / "tiger.symbolic.pomdp")
    tiger = apx.Model.import_pomdp(ROOT.parent / "shared" / "data" / "pomdp" / "tiger.symbolic.pomdp", rationalize=1e-9)
    embedded = apx.Model.load(MODELS / "tiger.json").to_dict()
    for key in ("states", "observations", "actions", "initial", "transition_by_action", "emission"):
        assert tiger.to_dict()[key] == embedded[key]


def test_the_gil_is_released_while_the_engine_runs():
    m = apx.Model.load(MODELS / "memory2.json")
    p = apx.Policy.load(MODELS / "memory2-policy.json", m)
    took = []
    def work():
        start = time.perf_counter()
        apx.exact(m, p, horizon=6, mode="tree", threads=1)  # about a second, on one core
        took.append(time.perf_counter() - start)
    t = threading.Thread(target=work)
    last, gap = time.perf_counter(), 0.0
    t.start()
    while t.is_alive():  # the main thread runs Python only while the worker lets go of the GIL
        now = time.perf_counter()
        gap, last = max(gap, now - last), now
    t.join()
    # held through the call, the GIL would stop this loop for the whole run: one gap of about `took`
    assert gap < took[0] / 2, (gap, took)


def test_ctrl_c_raises_keyboard_interrupt():
    code = ("import apx, sys; m = apx.Model.load(sys.argv[1]); p = apx.Policy.load(sys.argv[2], m); "
            "print('running', flush=True); apx.exact(m, p, horizon=16, mode='tree', max_work=1e15)")
    proc = subprocess.Popen([sys.executable, "-c", code, str(MODELS / "memory2.json"),
                             str(MODELS / "memory2-policy.json")], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            text=True)
    try:
        assert proc.stdout.readline().strip() == "running"
        time.sleep(0.5)
        proc.send_signal(signal.SIGINT)
        _, err = proc.communicate(timeout=30)  # without the engine's interrupt flag: hours
    finally:
        proc.kill()
    assert proc.returncode != 0
    assert "KeyboardInterrupt" in err


def test_optimize_and_gridworld_match_the_cli():
    for model, T, arithmetic in [("memory2.json", 3, "exact"), ("tiger.json", 5, "exact"), ("memory2.json", 4, "interval")]:
        m = apx.Model.load(MODELS / model)
        r = apx.optimize(m, T, arithmetic=arithmetic)
        out = subprocess.run([str(CLI), "optimize", str(MODELS / model), "--horizon", str(T), "--json", "--arithmetic",
                              arithmetic, "--table", ""], check=True, capture_output=True, text=True).stdout
        c = json.loads(out)
        assert r.arithmetic == c["arithmetic"]
        assert (r.optimum.lower_text, r.optimum.upper_text) == (c["optimum"]["lower"], c["optimum"]["upper"])
        if arithmetic == "exact":  # the table's policy attains the optimum
            p = apx.Policy.from_dict({"memory": T, "parameterization": "probabilities",
                                      "rows": [{"history": list(h), "values": {a: 1}} for h, a in r.table.items()]}, m)
            h = apx.exact(m, p, T, gradient=False).entropy
            assert h.lower <= r.optimum.upper and r.optimum.lower <= h.upper
    g = apx.gridworld()
    cli = json.loads(subprocess.run([str(CLI), "gridworld"], check=True, capture_output=True, text=True).stdout)
    assert g.to_dict()["transition"] == cli["transition"]


def test_sample_and_train_match_the_cli(tmp_path):
    m = apx.Model.load(MODELS / "memory2.json")
    p = apx.Policy.load(MODELS / "memory2-logits.json", m)
    s = apx.sample(m, p, 3, samples=500, seed=4)
    assert "not certified" in s.arithmetic and s.gradient.shape == (p._p.n_memory, len(m.actions))
    out = subprocess.run([str(CLI), "sample", str(MODELS / "memory2.json"), str(MODELS / "memory2-logits.json"), "-T", "3",
                          "-M", "500", "--batches", "1", "--seed", "4"], check=True, capture_output=True,
                         text=True).stdout.splitlines()
    header, row = out[0].split(","), out[1].split(",")
    assert float(row[header.index("entropy")]) == s.entropy
    # training: the same records as apx train, and the progress callback sees each of them
    seen = []
    policy, log = apx.train(m, 3, memory=1, samples=200, iterations=5, seed=2, progress=seen.append)
    assert [r["iteration"] for r in seen] == [1, 2, 3, 4, 5] and seen == log
    csv = tmp_path / "log.csv"
    subprocess.run([str(CLI), "train", str(MODELS / "memory2.json"), "-T", "3", "-K", "1", "-M", "200", "-N", "5",
                    "--seed", "2", "-o", str(tmp_path / "p.json"), "--log", str(csv), "--progress", "never"],
                   check=True, capture_output=True)
    rows = csv.read_text().splitlines()
    assert [float(r.split(",")[1]) for r in rows[1:]] == [r["entropy"] for r in log]
    # the final policy is the CLI's, logit for logit
    final = apx.Policy.load(tmp_path / "p.json", m)
    assert apx.exact(m, final, 2).entropy.lower == apx.exact(m, policy, 2).entropy.lower
    def stop(record):
        raise RuntimeError("stop at %d" % record["iteration"])
    with pytest.raises(RuntimeError, match="stop at 1"):
        apx.train(m, 3, memory=1, samples=50, iterations=100, progress=stop)


def test_verify_matches_the_cli():
    rows = apx.verify(claims=["P2.a", "P3.d", "T1"], models=MODELS, cases=6, general_cases=4, max_horizon=2)
    got = {(c.id, c.model_class): c for c in rows}
    assert set(got) == {(i, k) for i in ("P2.a", "P3.d", "T1") for k in ("paper", "general")}
    assert got[("P2.a", "paper")].verdict == "HOLDS" and got[("P3.d", "general")].verdict == "REFUTED"
    assert got[("P3.d", "paper")].counterexample["horizon"] == 0
    out = subprocess.run([str(CLI), "verify", "--claims", "P2.a,P3.d,T1", "--models", str(MODELS), "--cases", "6",
                          "--general-cases", "4", "--max-horizon", "2", "--json", "--report", ""],
                         check=True, capture_output=True, text=True).stdout
    cli = {(c["id"], c["class"]): c for c in json.loads(out)["claims"]}
    for key, c in got.items():
        assert (c.verdict, c.evidence) == (cli[key]["verdict"], cli[key]["evidence"])
    with pytest.raises(apx.InputError, match="unknown claim id"):
        apx.verify(claims=["P9"], models=MODELS)


def test_results_outlive_their_model_and_policy():
    import gc
    m = apx.Model.load(MODELS / "memory2.json")
    p = apx.Policy.load(MODELS / "memory2-policy.json", m)
    r = apx.exact(m, p, 2, hessian=True)
    o = apx.optimize(m, 2)
    expected = (r.entropy.lower, r.gradient.mid.copy(), o.optimum.upper)
    del m, p
    gc.collect()
    assert (r.entropy.lower, o.optimum.upper) == (expected[0], expected[2])
    assert (r.gradient.mid == expected[1]).all() and r.hessian[0, 0].upper >= r.hessian[0, 0].lower
    # a policy keeps its model alive; the model's native object is a copy, not a view
    m = apx.Model.load(MODELS / "memory2.json")
    p = apx.Policy.load(MODELS / "memory2-policy.json", m)
    del m
    gc.collect()
    assert p.memory_states[0] == () and apx.exact(p._model, p, 1).entropy.lower > 0


def test_exact_reports_progress_and_a_raising_callback_stops_it():
    m = apx.Model.load(MODELS / "memory2.json")
    p = apx.Policy.load(MODELS / "memory2-policy.json", m)
    seen = []
    r = apx.exact(m, p, 6, mode="tree", threads=2, progress=lambda f, stage: seen.append(f))
    assert seen and all(0 <= f <= 1 for f in seen) and r.entropy.lower > 0
    calls = []
    def stop(fraction, stage):
        calls.append(fraction)
        raise RuntimeError("enough at %.2f" % fraction)
    with pytest.raises(RuntimeError, match="enough"):
        apx.exact(m, p, 6, mode="tree", threads=2, progress=stop)
    assert len(calls) == 1  # not called again once it raised


def test_posterior_table_is_exact_and_consistent_with_the_entropy():
    import math
    m = apx.Model.load(MODELS / "prop1.json")
    p = apx.Policy.load(MODELS / "prop1-policy.json", m)
    rows = apx.posterior(m, p, 2)
    assert sum(r["probability"] for r in rows) == 1
    assert all(sum(r["posterior"].values()) == 1 for r in rows)
    h = -sum(float(r["probability"]) * sum(float(x) * math.log2(x) for x in r["posterior"].values() if x > 0)
             for r in rows)
    e = apx.exact(m, p, 2, gradient=False).entropy
    assert abs(h - e.mid) < 1e-12
    m2 = apx.Model.load(MODELS / "memory2.json")
    with pytest.raises(apx.InputError, match="rational policy probabilities"):
        apx.posterior(m2, apx.Policy.load(MODELS / "memory2-logits.json", m2), 1)
    # a policy made for another model is refused, not read out of bounds
    with pytest.raises(apx.InputError, match="other observations or actions"):
        apx.exact(m, apx.Policy.load(MODELS / "memory2-policy.json", m2), 1)


def test_check_values_matches_the_cli_and_refuses_typos(tmp_path):
    m = apx.Model.load(MODELS / "memory2.json")
    p = apx.Policy.load(MODELS / "memory2-policy.json", m)
    r = apx.exact(m, p, 3, hessian=True)
    D = len(r.gradient)
    param = [{"history": list(h), "action": a} for h in p.memory_states for a in m.actions]
    # apx's own midpoints, one gradient entry pushed 1e-9 off: that one is outside, the rest inside
    grad = [float(e.mid) for e in r.gradient.items]
    grad[1] += 1e-9
    doc = {"entropy": repr(r.entropy.mid), "gradient": [dict(param[k], value=repr(grad[k])) for k in range(D)],
           "hessian": [{"row": param[i], "col": param[j], "value": repr(r.hessian[i * D + j].mid)}
                       for i in range(D) for j in range(D)]}
    path = tmp_path / "values.json"
    path.write_text(json.dumps(doc))
    cli = subprocess.run([str(CLI), "check-values", str(MODELS / "memory2.json"), str(MODELS / "memory2-policy.json"),
                          "--horizon", "3", "--values", str(path), "--json"], capture_output=True, text=True)
    assert cli.returncode == 1
    c = json.loads(cli.stdout)
    py = apx.check_values(m, p, 3, path)
    assert not py and c["pass"] is False
    assert [v.name for v in py.values] == [v["name"] for v in c["values"]]
    assert [(v.enclosure.lower_text, v.enclosure.upper_text) for v in py.values] == \
        [(v["lower"], v["upper"]) for v in c["values"]]
    assert [v.outside for v in py.values] == [True] + [False] * (len(py.values) - 1)
    assert py.values[0].name.startswith("dH/dtheta") and "OUTSIDE" in py.table()
    # the same numbers as a dict with arrays, floats taken as exact doubles
    arr = apx.check_values(m, p, 3, {"entropy": r.entropy.mid, "gradient": np.array(grad).reshape(r.gradient.shape),
                                     "hessian": r.hessian.mid}, tolerance=1e-12)
    assert [v.name for v in arr.values][:1] == [py.values[0].name] and not arr
    assert apx.check_values(m, p, 3, {"entropy": r.entropy.mid, "gradient": grad}, tolerance=1e-8)
    for bad, where in [({"entropy": 0.1, "gradients": []}, "/gradients"),
                       ({"entropy": 0.1, "gradient": [dict(param[0], value=0.0), dict(param[0], value=0.0)]}, "/gradient/1"),
                       ({"entropy": 0.1, "gradient": [{"history": ["nowhere"], "action": m.actions[0], "value": 0}]},
                        "/gradient/0"),
                       ({"entropy": 0.1, "gradient": [0.0]}, "logits")]:
        with pytest.raises(apx.InputError, match=where):
            apx.check_values(m, p, 3, bad)
    with pytest.raises(apx.InputError, match="require"):
        apx.check_values(m, p, 3, {"entropy": 0.1}, require="gradient")


def test_gridworld_variants_match_the_cli_and_bad_specs_are_input_errors():
    g = apx.gridworld(rows=4, cols=4, obstacles=[], starts=[((0, 0), "1/2"), ((3, 0), 0.5)], goals=[(3, 3)],
                      sensors=[[(1, 1), (1, 2)], [(2, 2)]], slip=Fraction(1, 20), temperature=0.05, robot_lag=True)
    cli = json.loads(subprocess.run([str(CLI), "gridworld", "--rows", "4", "--cols", "4", "--obstacles", "", "--starts",
                                     "0,0:1/2 3,0:1/2", "--goals", "3,3", "--sensor", "1,1 1,2", "--sensor", "2,2",
                                     "--slip", "1/20", "--temperature", "0.05", "--robot-lag"],
                                    check=True, capture_output=True, text=True).stdout)
    d = g.to_dict()
    for key in ("states", "initial", "transition", "emission"):
        assert d[key] == cli[key], key
    for spec, message in [(dict(starts=[((3, 0), "1/3")]), "sum to 1/3"), (dict(obstacles=[(9, 9)]), "outside"),
                          (dict(softmax_q="final"), "softmax_q"), (dict(slip="one tenth"), "slip"),
                          (dict(goals=[1, 2]), "goals")]:
        with pytest.raises(apx.InputError, match=message):
            apx.gridworld(**spec)


def test_optimize_reports_progress_and_a_raising_callback_stops_it():
    m = apx.Model.load(MODELS / "tiger.json")
    seen = []
    r = apx.optimize(m, 6, arithmetic="exact", progress=lambda f, stage: seen.append((f, stage)))
    # the fraction is the share of the projected run time (it steps back when the projection grows)
    assert seen and all(0 <= f <= 1 for f, _ in seen)
    assert seen[0][1] == "depth 0" and seen[-1][1] == "depth 6"
    assert r.optimum.lower_text == apx.optimize(m, 6, arithmetic="exact").optimum.lower_text

    def stop(fraction, stage):
        raise RuntimeError("stopped by the callback")

    with pytest.raises(RuntimeError, match="stopped by the callback"):
        apx.optimize(m, 8, arithmetic="exact", progress=stop)


def test_mpmath_endpoints_round_outward_at_the_runs_precision():
    mpmath = pytest.importorskip("mpmath")
    m = apx.Model.load(MODELS / "memory2.json")
    p = apx.Policy.load(MODELS / "memory2-policy.json", m)
    h = apx.exact(m, p, 3).entropy
    exact = lambda x: Fraction(int(x.man_exp[0])) * Fraction(2) ** int(x.man_exp[1])
    for prec in (None, 24, 53, 200):
        lo, hi = h.mpf(prec)
        assert isinstance(lo, mpmath.mpf) and lo.context is mpmath.mp
        assert exact(lo) <= h.lower <= h.upper <= exact(hi)
        bits = prec or h.precision
        assert max(int(lo.man_exp[0]).bit_length(), int(hi.man_exp[0]).bit_length()) <= bits
        if prec == 24:  # 24 bits cannot hold a 1e-25-wide enclosure: the rounding is visible and outward
            assert exact(lo) < h.lower and exact(hi) > h.upper


def test_every_public_function_and_method_has_a_docstring():
    import inspect
    import apx.testing
    missing = []
    for name in apx.__all__:
        obj = getattr(apx, name)
        if not (inspect.getdoc(obj) or "").strip():
            missing.append(name)
        if inspect.isclass(obj):
            for key, value in vars(obj).items():
                f = value.__func__ if isinstance(value, (classmethod, staticmethod)) else value
                if not key.startswith("_") and inspect.isfunction(f) and not (inspect.getdoc(f) or "").strip():
                    missing.append(name + "." + key)
    for name in ("assert_entropy", "assert_gradient"):
        if not inspect.getdoc(getattr(apx.testing, name)):
            missing.append("testing." + name)
    assert not missing


def test_an_imported_models_file_horizon_beside_apxs():
    tiger = apx.Model.load(MODELS / "tiger.json")  # apx import's output: two apx steps per file step
    p = apx.Policy.load(MODELS / "tiger-policy.json", tiger)
    whole = apx.exact(tiger, p, horizon=3, gradient=False)
    assert whole.file_horizon["horizon"] == 2 and whole.file_horizon["whole_file_steps"]
    assert whole.file_horizon["text"].startswith("file horizon 2 ")
    half = apx.exact(tiger, p, horizon=4, gradient=False)  # ends on file step 3's act step
    assert half.file_horizon["horizon"] == 2 and not half.file_horizon["whole_file_steps"]
    assert "--horizon 5" in half.file_horizon["text"]
    assert half.entropy.lower <= whole.entropy.upper and whole.entropy.lower <= half.entropy.upper
    m = apx.Model.load(MODELS / "memory2.json")
    assert apx.exact(m, apx.Policy.load(MODELS / "memory2-policy.json", m), horizon=2, gradient=False).file_horizon is None

// The three arithmetics agree: exact rationals, double and MPFI intervals enclose each other, the
// uncertified double lands near them, and logit policies are certified in interval arithmetic.
#include <catch2/catch.hpp>

#include "catch_checks.hpp"
#include "helpers.hpp"

using namespace apx;
using namespace apx::test;

TEST_CASE("exact, interval and double agree; the certified ones enclose each other", "[arithmetic]") {
  Model m = load_model(model_path("memory2.json"));
  Policy p = load_policy(model_path("memory2-policy.json"), m);
  for (int T = 0; T <= 3; ++T) {
    EngineResult ex = evaluate(m, p, options(T, Arithmetic::Exact, Mode::Merged, 1, true));
    EngineResult iv = evaluate(m, p, options(T, Arithmetic::Interval, Mode::Merged, 1, true));
    EngineOptions mo = options(T, Arithmetic::Interval, Mode::Tree, 1, true);
    mo.precision_bits = 200;
    EngineResult mp = evaluate(m, p, mo);
    EngineResult db = evaluate(m, p, options(T, Arithmetic::Double, Mode::Merged, 1, true));
    CHECK(ex.arithmetic == "exact");
    CHECK(iv.arithmetic == "interval");
    CHECK(db.arithmetic == "double");
    require_overlap(ex, iv, "exact vs double intervals, T=" + std::to_string(T));
    require_overlap(ex, mp, "exact vs MPFI intervals, T=" + std::to_string(T));
    CHECK(iv.entropy.width() < 1e-12);
    CHECK(mp.entropy.width() < 1e-50);
    // the uncertified double lands near the certified value
    CHECK(std::abs(db.entropy.lo - ex.entropy.lo) < 1e-12);
    for (std::size_t i = 0; i < ex.gradient.size(); ++i) CHECK(std::abs(db.gradient[i].lo - ex.gradient[i].lo) < 1e-11);
    for (std::size_t i = 0; i < ex.hessian.size(); ++i) CHECK(std::abs(db.hessian[i].lo - ex.hessian[i].lo) < 1e-10);
  }
}

TEST_CASE("logit policies: exact arithmetic refuses, interval certifies", "[arithmetic]") {
  Model m = load_model(model_path("memory2.json"));
  Policy p = load_policy(model_path("memory2-logits.json"), m);
  CHECK_FALSE(p.has_rational_probabilities());
  CHECK_THROWS_WITH(evaluate(m, p, options(2, Arithmetic::Exact, Mode::Merged)), Catch::Contains("arithmetic = interval"));
  EngineResult iv = evaluate(m, p, options(2, Arithmetic::Interval, Mode::Merged));
  EngineOptions mo = options(2, Arithmetic::Interval, Mode::Merged);
  mo.precision_bits = 128;
  EngineResult mp = evaluate(m, p, mo);
  CHECK(overlaps(iv.entropy, mp.entropy));
  CHECK(mp.entropy.width() < 1e-30);
}

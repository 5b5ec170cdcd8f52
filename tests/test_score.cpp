// The score identity's derivatives (Derivatives::Score) against the jets (the independent
// reference) on seeded random models: both policy kinds, memory K 0-2, horizons 0-4, every
// arithmetic. Certified enclosures must overlap entry by entry; doubles must agree closely.
#include <catch2/catch.hpp>

#include <cmath>

#include "apx/common/error.hpp"
#include "apx/claims/random_model.hpp"
#include "helpers.hpp"

using namespace apx;
using namespace apx::test;

namespace {
void require_consistent(const EngineResult& jets, const EngineResult& score, bool certified, const std::string& where) {
  INFO(where);
  CHECK(score.derivatives == "score");
  CHECK(jets.derivatives == "jets");
  CHECK(score.sequences == jets.sequences);
  REQUIRE(score.gradient.size() == jets.gradient.size());
  REQUIRE(score.hessian.size() == jets.hessian.size());
  auto same = [&](const Enclosure& a, const Enclosure& b, const std::string& what) {
    INFO(what << ": jets [" << a.lower << ", " << a.upper << "], score [" << b.lower << ", " << b.upper << "]");
    if (certified)
      CHECK(overlaps(a, b));
    else
      CHECK(std::fabs(a.lo - b.lo) <= 1e-12 * (1 + std::fabs(a.lo)));
  };
  same(jets.entropy, score.entropy, "H");
  for (std::size_t i = 0; i < jets.gradient.size(); ++i) same(jets.gradient[i], score.gradient[i], "gradient " + std::to_string(i));
  for (std::size_t i = 0; i < jets.hessian.size(); ++i) same(jets.hessian[i], score.hessian[i], "hessian " + std::to_string(i));
}
}  // namespace

TEMPLATE_TEST_CASE("score-identity derivatives agree with the jets on random models", "[score]", ExactRun, IntervalRun,
                   MpfiRun, DoubleRun) {
  int cases = 0;
  for (std::uint64_t seed = 1; seed <= 12; ++seed) {
    const RandomModelSpec spec{2 + static_cast<int>(seed % 2), 2, 2 + static_cast<int>(seed % 3 == 0), 0.3, 6};
    const Model m = random_model(seed, spec);
    for (bool logits : {false, true}) {
      if (logits && TestType::kind == Arithmetic::Exact) continue;  // softmax of logits is irrational
      const int K = static_cast<int>(seed % 3);
      const Policy p = random_policy(seed * 7 + logits, m, K, logits);
      const int T = static_cast<int>(seed % 5);
      EngineOptions o = run_options<TestType>(T, Mode::Tree, 1, true);
      o.derivatives = Derivatives::Jets;
      const EngineResult jets = evaluate(m, p, o);
      o.derivatives = Derivatives::Score;
      for (Mode mode : {Mode::Tree, Mode::Merged}) {
        o.mode = mode;
        const EngineResult score = evaluate(m, p, o);
        CHECK(score.mode == (mode == Mode::Tree ? "tree" : "merged"));
        require_consistent(jets, score, TestType::kind != Arithmetic::Double,
                           "seed " + std::to_string(seed) + (logits ? " logits" : " probabilities") + " K=" +
                               std::to_string(K) + " T=" + std::to_string(T) + " " + score.mode);
        ++cases;
      }
    }
  }
  CHECK(cases >= 24);
}

TEST_CASE("score-identity derivatives: 1 and 2 threads identical in tree and merged mode", "[score][threads]") {
  const Model m = load_model(model_path("memory2.json"));
  const Policy p = load_policy(model_path("memory2-logits.json"), m);
  for (Mode mode : {Mode::Tree, Mode::Merged}) {
    EngineOptions o = run_options<IntervalRun>(4, mode, 1, true);
    o.derivatives = Derivatives::Score;
    const EngineResult one = evaluate(m, p, o);
    o.threads = 2;
    const EngineResult two = evaluate(m, p, o);
    CHECK(one.entropy.lower == two.entropy.lower);
    CHECK(one.entropy.upper == two.entropy.upper);
    for (std::size_t i = 0; i < one.hessian.size(); ++i) {
      CHECK(one.hessian[i].lower == two.hessian[i].lower);
      CHECK(one.hessian[i].upper == two.hessian[i].upper);
    }
  }
}

TEST_CASE("the score path's Hessian diagonal against a central difference of H", "[score]") {
  // Independent of the jets: d2H/dtheta^2 of the first logit by (H(+h) - 2 H + H(-h)) / h^2
  // (the softmax's second derivative, -N_q pi_a (1 - pi_a), lives on this diagonal).
  const Model m = load_model(model_path("memory2.json"));
  const Policy p = load_policy(model_path("memory2-logits.json"), m);
  EngineOptions o = run_options<MpfiRun>(3, Mode::Tree, 1, true);
  o.derivatives = Derivatives::Score;
  const EngineResult score = evaluate(m, p, o);
  const std::size_t D = static_cast<std::size_t>(p.n_params());
  // the diagonal entry of the first logit against a central difference of H
  Policy plus = p, minus = p;
  const Rational h(1, 1000000);
  plus.values[0][0] += h;
  minus.values[0][0] -= h;
  o.gradient = o.hessian = false;
  const EngineResult hp = evaluate(m, plus, o), h0 = evaluate(m, p, o), hm = evaluate(m, minus, o);
  const double fd = (hp.entropy.lo - 2 * h0.entropy.lo + hm.entropy.lo) / (1e-12);
  CHECK(std::fabs(score.hessian[0].lo - fd) < 1e-3 * (1 + std::fabs(fd)));
  CHECK(D * D == score.hessian.size());
}

TEST_CASE("a run's results do not depend on the precision of an earlier run on the same thread", "[score]") {
  // Scratch buffers are reused per thread: one left at 160 bits must not carry them into a
  // 96-bit run, whose one-thread result would then differ from its two-thread result.
  const Model m = load_model(model_path("memory2.json"));
  const Policy p = load_policy(model_path("memory2-logits.json"), m);
  for (Derivatives d : {Derivatives::Score, Derivatives::Jets})
    for (Mode mode : {Mode::Tree, Mode::Merged}) {
      EngineOptions o = run_options<MpfiRun>(3, mode, 1, true);
      o.derivatives = d;
      o.precision_bits = 160;
      (void)evaluate(m, p, o);
      o.precision_bits = 96;
      const EngineResult after = evaluate(m, p, o);
      o.threads = 2;
      const EngineResult fresh = evaluate(m, p, o);
      INFO((d == Derivatives::Score ? "score " : "jets ") << after.mode);
      CHECK(after.entropy.lower == fresh.entropy.lower);
      for (std::size_t i = 0; i < after.hessian.size(); ++i) {
        CHECK(after.hessian[i].lower == fresh.hessian[i].lower);
        CHECK(after.hessian[i].upper == fresh.hessian[i].upper);
      }
    }
}

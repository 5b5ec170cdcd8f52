// Bounds mode (two inductions in doubles rounded down and up): H, the gradient and the Hessian
// must enclose the exact engine's values, on random models and policies of every memory,
// rational and logit.
#include <catch2/catch.hpp>

#include "apx/engine/bounds.hpp"
#include "apx/claims/random_model.hpp"
#include "helpers.hpp"

using namespace apx;
using namespace apx::test;

namespace {
// The reference a holds the true value; b must too. When a is exact (width 0, or an MPFI
// enclosure of a value that is exactly 0) b must contain it; otherwise both are enclosures of the
// same number, so they must overlap.
bool consistent(const Enclosure& a, const Enclosure& b) {
  if (lower_q(a) == upper_q(a)) return lower_q(b) <= lower_q(a) && upper_q(a) <= upper_q(b);
  if (lower_q(a) < 0 && upper_q(a) > 0 && a.width() < 1e-30) return lower_q(b) <= 0 && 0 <= upper_q(b);
  return overlaps(a, b);
}
}  // namespace

TEST_CASE("bounds mode encloses the exact H, gradient and Hessian; one thread or two give the same bounds", "[bounds][threads]") {
  int compared = 0, logit_cases = 0, hessian_cases = 0;
  const int seeds = scaled(24);
  for (std::uint64_t seed = 1; seed <= static_cast<std::uint64_t>(seeds); ++seed) {
    RandomModelSpec spec{2 + static_cast<int>(seed % 3), 2 + static_cast<int>(seed % 2), 2, 0.3, 6};
    Model m = random_model(seed, spec);
    const bool logits = seed % 2 == 0;
    Policy p = random_policy(seed, m, static_cast<int>(seed % 3), logits);
    logit_cases += logits;
    for (int T : {0, 1, 2, 3}) {
      // the reference: exact for rational policies, 128-bit MPFI (exact merge tests) for logits;
      // the Hessian at every other seed (the jets: the reference that uses no identity)
      const bool hessian = seed % 2 == 1 || seed % 4 == 0;
      EngineOptions ro = options(T, logits ? Arithmetic::Interval : Arithmetic::Exact, Mode::Tree, 1, hessian);
      ro.precision_bits = 128;
      ro.derivatives = Derivatives::Jets;
      EngineResult ref = evaluate(m, p, ro);
      EngineOptions bo = options(T, Arithmetic::Interval, Mode::Bounds, 2, hessian);
      EngineResult b = evaluate(m, p, bo);
      INFO("seed " << seed << " T=" << T << " K=" << p.memory << (logits ? " logits" : "") << ": reference ["
                   << ref.entropy.lower << ", " << ref.entropy.upper << "], bounds [" << b.entropy.lower << ", "
                   << b.entropy.upper << "]");
      CHECK(b.mode == "bounds");
      CHECK(consistent(ref.entropy, b.entropy));
      CHECK(b.entropy.width() < 1e-12);
      REQUIRE(b.gradient.size() == ref.gradient.size());
      for (std::size_t i = 0; i < b.gradient.size(); ++i) {
        INFO("gradient " << i << ": reference [" << ref.gradient[i].lower << ", " << ref.gradient[i].upper
                         << "], bounds [" << b.gradient[i].lower << ", " << b.gradient[i].upper << "]");
        CHECK(consistent(ref.gradient[i], b.gradient[i]));
        CHECK(b.gradient[i].width() < 1e-11);
      }
      REQUIRE(b.hessian.size() == ref.hessian.size());
      hessian_cases += hessian && T > 0;
      for (std::size_t i = 0; i < b.hessian.size(); ++i) {
        INFO("Hessian " << i << ": reference [" << ref.hessian[i].lower << ", " << ref.hessian[i].upper << "], bounds ["
                        << b.hessian[i].lower << ", " << b.hessian[i].upper << "]");
        CHECK(consistent(ref.hessian[i], b.hessian[i]));
        CHECK(b.hessian[i].width() < 1e-10);
      }
      bo.threads = 1;
      EngineResult one = evaluate(m, p, bo);
      CHECK(one.entropy.lower == b.entropy.lower);
      CHECK(one.entropy.upper == b.entropy.upper);
      for (std::size_t i = 0; i < b.hessian.size(); ++i) CHECK(one.hessian[i].lower == b.hessian[i].lower);
      // double: one pass to nearest, close to the certified value
      EngineResult db = evaluate(m, p, options(T, Arithmetic::Double, Mode::Bounds, 1, hessian));
      CHECK(db.arithmetic == "double");
      CHECK(std::abs(db.entropy.lo - b.entropy.lo) < 1e-12);
      for (std::size_t i = 0; i < b.hessian.size(); ++i) CHECK(std::abs(db.hessian[i].lo - b.hessian[i].lo) < 1e-10);
      ++compared;
    }
  }
  CHECK(compared == 4 * seeds);
  CHECK(logit_cases == seeds / 2);
  if (seeds == 24) CHECK(hessian_cases == 54);
}

TEST_CASE("bounds mode on the embedded models, deeper: encloses the exact merged value", "[bounds]") {
  for (const char* name : {"erasure", "memory2", "reset-erasure", "two-sensors", "binary-symmetric"}) {
    Model m = load_model(model_path(std::string(name) + ".json"));
    Policy p = load_policy(model_path(std::string(name) + "-policy.json"), m);
    for (int T : {4, 6}) {
      EngineOptions eo = options(T, Arithmetic::Exact, Mode::Merged);
      EngineResult ex = evaluate(m, p, eo);
      EngineResult b = evaluate(m, p, options(T, Arithmetic::Interval, Mode::Bounds, 2));
      INFO(name << " T=" << T);
      CHECK(consistent(ex.entropy, b.entropy));
      CHECK(b.sequences == ex.sequences);
      for (std::size_t i = 0; i < b.gradient.size(); ++i) CHECK(consistent(ex.gradient[i], b.gradient[i]));
    }
  }
}

TEST_CASE("bounds mode's Hessian on the embedded models, deeper, against the exact merged jets", "[bounds]") {
  // merged beliefs carry the pair masses of many histories: T=5 merges far more than T <= 3
  int merged_more = 0;
  for (const char* name : {"erasure", "memory2", "two-sensors"}) {
    Model m = load_model(model_path(std::string(name) + ".json"));
    Policy p = load_policy(model_path(std::string(name) + "-policy.json"), m);
    const int T = 5;
    EngineOptions eo = options(T, Arithmetic::Exact, Mode::Merged, 1, true);
    eo.derivatives = Derivatives::Jets;
    EngineResult ex = evaluate(m, p, eo);
    EngineResult b = evaluate(m, p, options(T, Arithmetic::Interval, Mode::Bounds, 2, true));
    INFO(name << " T=" << T);
    REQUIRE(b.hessian.size() == ex.hessian.size());
    for (std::size_t i = 0; i < b.hessian.size(); ++i) {
      INFO("Hessian " << i << ": exact [" << ex.hessian[i].lower << ", " << ex.hessian[i].upper << "], bounds ["
                      << b.hessian[i].lower << ", " << b.hessian[i].upper << "]");
      CHECK(consistent(ex.hessian[i], b.hessian[i]));
      CHECK(b.hessian[i].width() < 1e-10);
    }
    merged_more += b.classes * 4 < std::stod(b.sequences);
  }
  CHECK(merged_more >= 2);
}

TEST_CASE("bounds mode on a coarse merge grid: still encloses the exact value, only wider", "[bounds]") {
  int wider = 0;
  for (const char* name : {"erasure", "memory2", "reset-erasure", "two-sensors", "binary-symmetric"}) {
    Model m = load_model(model_path(std::string(name) + ".json"));
    Policy p = load_policy(model_path(std::string(name) + "-policy.json"), m);
    const int T = 6;
    EngineResult ex = evaluate(m, p, options(T, Arithmetic::Exact, Mode::Merged));
    EngineResult fine = evaluate(m, p, options(T, Arithmetic::Interval, Mode::Bounds, 2));
    for (int bits : {3, 10}) {
      EngineOptions o = options(T, Arithmetic::Interval, Mode::Bounds, 2);
      o.merge_bits = bits;
      EngineResult b = evaluate(m, p, o);
      INFO(name << " merge bits " << bits << ": [" << b.entropy.lower << ", " << b.entropy.upper << "]");
      CHECK(consistent(ex.entropy, b.entropy));
      for (std::size_t i = 0; i < b.gradient.size(); ++i) CHECK(consistent(ex.gradient[i], b.gradient[i]));
      CHECK(b.classes <= fine.classes);
      wider += b.entropy.width() > 1e3 * fine.entropy.width();
    }
  }
  CHECK(wider >= 3);  // the grid is honoured: coarse merges widen the enclosure
  EngineOptions o = options(3, Arithmetic::Interval, Mode::Merged);
  o.merge_bits = 12;
  Model m = load_model(model_path("memory2.json"));
  Policy p = load_policy(model_path("memory2-policy.json"), m);
  CHECK_THROWS_WITH(evaluate(m, p, o), Catch::Contains("mode = bounds"));
  o.mode = Mode::Bounds;
  o.merge_bits = 60;
  CHECK_THROWS_WITH(evaluate(m, p, o), Catch::Contains("[1, 52]"));
}

TEST_CASE("bounds mode refuses what it cannot do, with the fix", "[bounds]") {
  Model m = load_model(model_path("memory2.json"));
  Policy p = load_policy(model_path("memory2-policy.json"), m);
  EngineOptions o = options(2, Arithmetic::Exact, Mode::Bounds);
  CHECK_THROWS_WITH(evaluate(m, p, o), Catch::Contains("arithmetic = interval"));
  // the Hessian's pair masses over the memory budget (just above what the Hessian's own
  // accumulators are checked for, so that the pairs are what refuses)
  o = options(9, Arithmetic::Interval, Mode::Bounds, 2, true);
  o.max_memory = 2000.0 * p.n_params() * p.n_params() * 1.01;
  CHECK_THROWS_WITH(evaluate(m, p, o), Catch::Contains("parameter-pair masses") && Catch::Contains("max_memory"));
  // past the budget: not refused, but bounded from the levels that fit, the exact value inside
  o = options(6, Arithmetic::Interval, Mode::Bounds);
  const EngineResult whole = evaluate(m, p, o);
  o.max_work = 3;
  const EngineResult cut = evaluate(m, p, o);
  REQUIRE(cut.frontier.used);
  CHECK_FALSE(cut.frontier.reached);
  CHECK(cut.frontier.stopped == "budget");
  CHECK(cut.gradient.empty());
  REQUIRE(cut.notes.size() == 1);
  CHECK_THAT(cut.notes[0], Catch::Contains("fits") && Catch::Contains("bounding H from the levels that fit"));
  CHECK(cut.entropy.lo <= whole.entropy.lo);
  CHECK(whole.entropy.hi <= cut.entropy.hi);
  CHECK(cut.entropy.width() > whole.entropy.width());
}

TEST_CASE("policy probability bounds bracket the softmax", "[bounds]") {
  Model m = load_model(model_path("memory2.json"));
  Policy p = load_policy(model_path("memory2-logits.json"), m);
  const std::vector<double> lo = policy_probability_bounds(p, -1), hi = policy_probability_bounds(p, 1),
                            mid = policy_probability_bounds(p, 0);
  for (int q = 0; q < p.n_memory(); ++q) {
    double sum_lo = 0, sum_hi = 0;
    for (int a = 0; a < p.n_actions; ++a) {
      const std::size_t i = static_cast<std::size_t>(p.param_index(q, a));
      CHECK(lo[i] <= mid[i]);
      CHECK(mid[i] <= hi[i]);
      CHECK(hi[i] - lo[i] < 1e-15);
      sum_lo += lo[i];
      sum_hi += hi[i];
    }
    CHECK(sum_lo <= 1.0 + 1e-15);
    CHECK(sum_hi >= 1.0 - 1e-15);
  }
}

TEST_CASE("bounds mode: the expected posterior of the true type encloses the exact one at every step", "[bounds]") {
  int compared = 0;
  for (std::uint64_t seed = 40; seed <= 51; ++seed) {
    RandomModelSpec spec{2 + static_cast<int>(seed % 3), 2 + static_cast<int>(seed % 2), 2, 0.3, 6};
    Model m = random_model(seed, spec);
    Policy p = random_policy(seed, m, static_cast<int>(seed % 3), false);
    const int T = 3;
    BoundsOptions o;
    o.horizon = T;
    o.posterior = true;
    BoundsResult b = bounds_policy_entropy(m, p, o);
    const std::size_t S = m.initial_support.size();
    REQUIRE(b.posterior_lower.size() == (T + 1) * S);
    for (int t = 0; t <= T; ++t) {
      // E[P(S0=k | y) | S0=k] = sum_y P(y) P(k|y)^2 / P(k), exactly from the posterior table
      std::vector<Rational> expect(S, Rational(0));
      for (const PosteriorRow& row : posterior_table(m, p, t, 1000000))
        for (std::size_t k = 0; k < S; ++k) expect[k] += row.probability * row.posterior[k] * row.posterior[k];
      for (std::size_t k = 0; k < S; ++k) {
        const Rational e = expect[k] / m.initial[m.initial_support[k]];
        INFO("seed " << seed << " t=" << t << " type " << k + 1 << ": exact " << e.convert_to<double>() << ", bounds ["
                     << b.posterior_lower[t * S + k] << ", " << b.posterior_upper[t * S + k] << "]");
        CHECK(Rational(b.posterior_lower[t * S + k]) <= e);
        CHECK(e <= Rational(b.posterior_upper[t * S + k]));
        CHECK(b.posterior_upper[t * S + k] - b.posterior_lower[t * S + k] < 1e-13);
        ++compared;
      }
    }
  }
  CHECK(compared == 96);
}

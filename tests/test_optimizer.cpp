// The paper's policy-gradient loop: reproducible for a seed, identical for any thread count,
// descending on H; logits written as the exact decimals of their doubles.
#include <catch2/catch.hpp>
#include <set>

#include "apx/engine.hpp"
#include "apx/error.hpp"
#include "apx/optimizer.hpp"
#include "apx/random_model.hpp"
#include "apx/sampler.hpp"
#include "helpers.hpp"

using namespace apx;

namespace {
double exact_entropy(const Model& m, const Policy& structure, const std::vector<double>& theta, int T) {
  EngineOptions o;
  o.horizon = T;
  o.arithmetic = Arithmetic::Interval;
  o.gradient = false;
  o.threads = 1;
  EngineResult r = evaluate(m, logits_policy(structure, theta), o);
  return 0.5 * (r.entropy.lo + r.entropy.hi);
}
}  // namespace

TEST_CASE("exact decimals of doubles read back as the same double's exact value", "[optimizer]") {
  CHECK(exact_decimal(0.1) == "0.1000000000000000055511151231257827021181583404541015625");
  CHECK(exact_decimal(-2.5) == "-2.5");
  CHECK(exact_decimal(0) == "0");
  CHECK(exact_decimal(3) == "3");
  for (double x : {0.7074855750319781, -1e-300, 123456.789, 5e-324})
    CHECK(*parse_rational(exact_decimal(x)) == Rational(x));
}

TEST_CASE("sampled policy gradient: reproducible, thread-independent, and it lowers H", "[optimizer]") {
  Model m = load_model(test::model_path("two-sensors.json"));
  Policy structure = zero_logits_policy(m, 1);
  TrainOptions o;
  o.horizon = 2;
  o.samples = 400;
  o.iterations = 60;
  o.step = 1.0;
  o.seed = 5;
  std::vector<double> init = initial_logits_uniform01(structure.n_params(), 5);
  for (double x : init) {
    CHECK(x >= 0);
    CHECK(x < 1);
  }
  std::vector<double> a = init, b = init, c = init;
  auto log_a = train_policy(m, structure, a, o, {});
  train_policy(m, structure, b, o, {});
  o.threads = 2;
  train_policy(m, structure, c, o, {});
  CHECK(a == b);  // same seed: the same run
  CHECK(a == c);  // any thread count: the same run
  REQUIRE(log_a.size() == 60);
  CHECK(log_a.front().entropy_se > 0);
  const double before = exact_entropy(m, structure, init, 2), after = exact_entropy(m, structure, a, 2);
  INFO("H before " << before << ", after " << after);
  CHECK(after < before - 0.01);
  // a different seed gives a different run
  std::vector<double> d = init;
  o.seed = 6;
  train_policy(m, structure, d, o, {});
  CHECK(d != a);
}

TEST_CASE("exact-gradient descent lowers H at every step for a small step", "[optimizer]") {
  Model m = load_model(test::model_path("two-sensors.json"));
  Policy structure = zero_logits_policy(m, 0);
  TrainOptions o;
  o.horizon = 2;
  o.iterations = 1;
  o.step = 0.2;
  o.gradient = GradientSource::Exact;
  std::vector<double> theta = initial_logits_uniform01(structure.n_params(), 1);
  double h = exact_entropy(m, structure, theta, 2);
  for (int i = 0; i < 5; ++i) {
    auto log = train_policy(m, structure, theta, o, {});
    CHECK(log[0].entropy == Approx(h).margin(1e-12));  // the engine's value at the point it stepped from
    const double next = exact_entropy(m, structure, theta, 2);
    CHECK(next < h);
    h = next;
  }
}

TEST_CASE("the fast sampler agrees with the exact value on the grid world at T = 3", "[optimizer]") {
  Model m = load_model(test::model_path("gridworld.json"));
  Policy p = load_policy(std::string(APX_SOURCE_DIR) + "/../shared/data/published-final-policy.json", m);
  SamplerOptions so;
  so.horizon = 3;
  so.samples = 20000;
  so.gradient = false;
  SampledEstimate e = sample_estimate(m, p, so);
  EngineOptions o;
  o.horizon = 3;
  o.arithmetic = Arithmetic::Interval;
  o.gradient = false;
  EngineResult r = evaluate(m, p, o);
  const double exact = 0.5 * (r.entropy.lo + r.entropy.hi);
  INFO("sampled " << e.entropy << " +- " << e.entropy_se << ", exact " << exact);
  CHECK(std::abs(e.entropy - exact) < 4.5 * e.entropy_se);  // |z| < 4.5: a false alarm about 1 in 10^5
}

TEST_CASE("the sampler's generator: the model itself changes nothing, a variant changes the estimate", "[optimizer]") {
  Model m = load_model(test::model_path("memory2.json"));
  Policy p = load_policy(test::model_path("memory2-logits.json"), m);
  SamplerOptions so;
  so.horizon = 3;
  so.samples = 3000;
  Sampler plain(m, p);
  Sampler same(m, p);
  same.set_generator(m);
  SampledEstimate a = plain.estimate(so), b = same.estimate(so);
  CHECK(a.entropy == b.entropy);
  CHECK(a.gradient == b.gradient);
  Model other = m;
  other.emission[0] = other.emission[1];  // a different sensor at state 0
  Sampler mismatched(m, p);
  mismatched.set_generator(other);
  CHECK(mismatched.estimate(so).entropy != a.entropy);
  Model wrong = m;
  wrong.observations[0] = "renamed";
  CHECK_THROWS_AS(mismatched.set_generator(wrong), InputError);
}

TEST_CASE("the sampler's two filters (N <= 64 pulls, larger models push) give the same estimate", "[optimizer]") {
  // The grid world padded with 40 unreachable states takes the general path; the trajectories
  // are the same draws, so the estimates differ only by the summation order.
  Model m = load_model(test::model_path("gridworld.json"));
  Policy p = load_policy(std::string(APX_SOURCE_DIR) + "/../shared/data/published-initial-policy.json", m);
  Model padded = m;
  const int N = m.n_states();
  for (int k = 0; k < 40; ++k) {
    padded.states.push_back("pad" + std::to_string(k));
    padded.initial.push_back(Rational(0));
    for (auto& row : padded.transition) row.push_back(Rational(0));
    padded.transition.emplace_back(N + 40, Rational(0));
    padded.transition.back()[N + k] = Rational(1);
    padded.emission.push_back(m.emission[0]);
  }
  REQUIRE(padded.n_states() > 64);
  SamplerOptions so;
  so.horizon = 10;
  so.samples = 2000;
  SampledEstimate a = sample_estimate(m, p, so), b = sample_estimate(padded, p, so);
  CHECK(std::abs(a.entropy - b.entropy) < 1e-12);
  REQUIRE(a.gradient.size() == b.gradient.size());
  for (std::size_t i = 0; i < a.gradient.size(); ++i) CHECK(std::abs(a.gradient[i] - b.gradient[i]) < 1e-12);
  CHECK(a.entropy > 0.5);  // the initial policy's H is about 0.77: a real estimate, not zeros
}

TEST_CASE("the sampler agrees with the exact H and gradient on random models (every lane width, short horizons)", "[optimizer]") {
  // Random models of 2..12 states, so that the initial support takes every lane width (1, 2,
  // 4, 8 and the general one); horizons from 0 (only the suffix table) to 3.
  std::set<std::size_t> supports;
  int checks = 0;
  for (std::uint64_t seed = 1; seed <= 20; ++seed) {
    RandomModelSpec spec{2 + static_cast<int>(seed % 11), 2 + static_cast<int>(seed % 3), 2, 0.2, 7};
    Model m = random_model(seed, spec);
    Policy p = random_policy(seed, m, static_cast<int>(seed % 3), true);
    supports.insert(m.initial_support.size());
    for (int T : {0, 1, 3}) {
      SamplerOptions so;
      so.horizon = T;
      so.samples = 20000;
      so.seed = seed;
      SampledEstimate e = sample_estimate(m, p, so);
      EngineOptions o;
      o.horizon = T;
      o.arithmetic = Arithmetic::Interval;
      EngineResult r = evaluate(m, p, o);
      INFO("seed " << seed << " T=" << T << " |S0|=" << m.initial_support.size() << ": sampled " << e.entropy
                   << " +- " << e.entropy_se << ", exact " << r.entropy.lo);
      // |z| < 5 for a fixed seed: a false alarm about 1 in 10^6 per check
      CHECK(std::abs(e.entropy - r.entropy.lo) <= 5 * e.entropy_se + 1e-12);
      REQUIRE(e.gradient.size() == r.gradient.size());
      for (std::size_t i = 0; i < e.gradient.size(); ++i)
        CHECK(std::abs(e.gradient[i] - r.gradient[i].lo) <= 5 * e.gradient_se[i] + 1e-12);
      ++checks;
    }
  }
  CHECK(checks == 60);
  CHECK(*supports.rbegin() > 8);  // the general lane path was taken
  CHECK(supports.count(1) + supports.count(2) > 0);
}

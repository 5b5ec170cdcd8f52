// The paper's policy-gradient loop: reproducible for a seed, identical for any thread count,
// descending on H; logits written as the exact decimals of their doubles.
#include <catch2/catch.hpp>
#include <set>

#include "apx/engine/engine.hpp"
#include "apx/common/error.hpp"
#include "apx/sampling/training.hpp"
#include "apx/claims/random_model.hpp"
#include "apx/sampling/sampler.hpp"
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

TEST_CASE("exact decimals of doubles read back as the same double's exact value", "[training]") {
  CHECK(exact_decimal(0.1) == "0.1000000000000000055511151231257827021181583404541015625");
  CHECK(exact_decimal(-2.5) == "-2.5");
  CHECK(exact_decimal(0) == "0");
  CHECK(exact_decimal(3) == "3");
  for (double x : {0.7074855750319781, -1e-300, 123456.789, 5e-324})
    CHECK(*parse_rational(exact_decimal(x)) == Rational(x));
}

TEST_CASE("sampled policy gradient: reproducible, thread-independent, and it lowers H", "[training][threads]") {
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

TEST_CASE("exact-gradient descent lowers H at every step for a small step", "[training]") {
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

TEST_CASE("the fast sampler agrees with the exact value on the grid world at T = 3", "[training]") {
  Model m = load_model(test::model_path("gridworld.json"));
  Policy p = load_policy(test::shared_path("data/published-final-policy.json"), m);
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

TEST_CASE("the sampler's generator: the model itself changes nothing, a variant changes the estimate", "[training]") {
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

TEST_CASE("the sampler's two filters (N <= 64 pulls, larger models push) give the same estimate", "[training]") {
  // The grid world padded with 40 unreachable states takes the general path; the trajectories
  // are the same draws, so the estimates differ only by the summation order.
  Model m = load_model(test::model_path("gridworld.json"));
  Policy p = load_policy(test::shared_path("data/published-initial-policy.json"), m);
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

TEST_CASE("the sampler agrees with the exact H and gradient on random models (every lane width, short horizons)", "[training]") {
  // Random models of 2..12 states, so that the initial support takes every lane width (1, 2,
  // 4, 8 and the general one); horizons from 0 (only the suffix table) to 3.
  // Seeds 21..40: general POMDPs (transitions that depend on the action), the same checks.
  std::set<std::size_t> supports;
  int checks = 0, general = 0, deep_checks = 0;
  for (std::uint64_t seed = 1; seed <= 40; ++seed) {
    RandomModelSpec spec{2 + static_cast<int>(seed % 11), 2 + static_cast<int>(seed % 3), 2, 0.2, 7};
    spec.action_dependent = seed > 20;
    Model m = random_model(seed, spec);
    general += m.action_dependent();
    Policy p = random_policy(seed, m, static_cast<int>(seed % 3), true);
    supports.insert(m.initial_support.size());
    // small general models also at T=8, past the suffix table's depth, so that the filter's
    // steps (one transition matrix per action) run; bounds mode is the reference there
    std::vector<int> horizons{0, 1, 3};
    const bool deep = m.action_dependent() && m.n_states() <= 4 && m.n_obs() <= 3;
    deep_checks += deep;
    if (deep) horizons.push_back(8);
    for (int T : horizons) {
      SamplerOptions so;
      so.horizon = T;
      so.samples = 20000;
      so.seed = seed;
      SampledEstimate e = sample_estimate(m, p, so);
      EngineOptions o;
      o.horizon = T;
      o.arithmetic = Arithmetic::Interval;
      if (T == 8) o.mode = Mode::Bounds;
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
  CHECK(checks == 120 + deep_checks);
  CHECK(deep_checks >= 3);
  CHECK(general >= 18);
  CHECK(*supports.rbegin() > 8);  // the general lane path was taken
  CHECK(supports.count(1) + supports.count(2) > 0);
}

namespace {
// E_{y ~ G}[H_M(S0 | y)] by brute force over every (query, observation) sequence, in doubles: the
// expectation the sampled estimator has when trajectories come from G and posteriors from M
// (memory-0 policy pi; the types of G and M correspond by their order).
double cross_entropy_brute_force(const Model& M, const Model& G, const std::vector<double>& pi, int T) {
  const int nA = M.n_actions(), nO = M.n_obs(), codes = nA * nO;
  long long count = 1;
  for (int t = 0; t <= T; ++t) count *= codes;
  auto d = [](const Rational& q) { return q.convert_to<double>(); };
  // f[k] = P(o_{0:T} | a_{0:T}, S0 = type k) under model X
  auto likelihoods = [&](const Model& X, const std::vector<int>& code) {
    std::vector<double> f;
    for (int s0 : X.initial_support) {
      std::vector<double> v(X.n_states(), 0.0);
      v[s0] = 1;
      for (int t = 0; t <= T; ++t) {
        const int a = code[t] / nO, o = code[t] % nO;
        for (int s = 0; s < X.n_states(); ++s) v[s] *= d(X.emission[s][a][o]);
        if (t == T) break;
        std::vector<double> w(X.n_states(), 0.0);
        for (int s = 0; s < X.n_states(); ++s)
          for (int u = 0; u < X.n_states(); ++u) w[u] += v[s] * d(X.transition_of(a)[s][u]);
        v = w;
      }
      double sum = 0;
      for (double x : v) sum += x;
      f.push_back(sum);
    }
    return f;
  };
  double total = 0;
  std::vector<int> code(T + 1);
  for (long long n = 0; n < count; ++n) {
    long long r = n;
    double policy = 1;
    for (int t = 0; t <= T; ++t) {
      code[t] = static_cast<int>(r % codes);
      r /= codes;
      policy *= pi[code[t] / nO];
    }
    const auto fg = likelihoods(G, code), fm = likelihoods(M, code);
    double pg = 0, z = 0;
    for (std::size_t k = 0; k < fg.size(); ++k) {
      pg += d(G.initial[G.initial_support[k]]) * fg[k];
      z += d(M.initial[M.initial_support[k]]) * fm[k];
    }
    if (pg == 0 || z == 0) continue;
    double h = 0;
    for (std::size_t k = 0; k < fm.size(); ++k) {
      const double p = d(M.initial[M.initial_support[k]]) * fm[k] / z;
      if (p > 0) h -= p * std::log2(p);
    }
    total += policy * pg * h;
  }
  return total;
}
}  // namespace

TEST_CASE("a mismatched generator shifts the sampled estimate as the exact calculation predicts", "[training]") {
  const Model m = load_model(test::model_path("memory2.json"));
  const int T = 2;
  Policy structure = zero_logits_policy(m, 0);
  const std::vector<double> theta = {0.3, -0.2, 0.5};
  std::vector<double> pi(3);
  double z = 0;
  for (int a = 0; a < 3; ++a) z += pi[a] = std::exp(theta[a]);
  for (double& x : pi) x /= z;
  // generators: the prior made uniform (as a sampler that draws the start uniformly), and
  // that with a static hidden state
  Model uniform = m;
  for (int s : uniform.initial_support) uniform.initial[s] = Rational(1, 3);
  Model uniform_static = uniform;
  for (int s = 0; s < m.n_states(); ++s)
    for (int t = 0; t < m.n_states(); ++t) uniform_static.transition[s][t] = s == t ? 1 : 0;
  const double h_model = cross_entropy_brute_force(m, m, pi, T);
  CHECK(std::abs(h_model - exact_entropy(m, structure, theta, T)) < 1e-12);  // the brute force itself
  for (const Model* g : {&uniform, &uniform_static}) {
    const double predicted = cross_entropy_brute_force(m, *g, pi, T);
    Sampler sampler(m, structure);
    sampler.set_logits(theta);
    sampler.set_generator(*g);
    SamplerOptions so;
    so.horizon = T;
    so.samples = 200000;
    so.seed = 3;
    so.gradient = false;
    const SampledEstimate e = sampler.estimate(so);
    INFO("H " << h_model << ", predicted with the generator " << predicted << ", sampled " << e.entropy << " +- " << e.entropy_se);
    CHECK(std::abs(predicted - h_model) > 10 * e.entropy_se);  // the shift is visible at this M
    CHECK(std::abs(e.entropy - predicted) < 5 * e.entropy_se);
    CHECK((e.entropy - h_model) * (predicted - h_model) > 0);  // in the predicted direction
  }
  // a generator with another number of types is refused
  Model two = m;
  two.initial[two.initial_support[2]] = 0;
  two.initial[two.initial_support[0]] += Rational(1, 6);
  two.initial_support.pop_back();
  Sampler sampler(m, structure);
  CHECK_THROWS_WITH(sampler.set_generator(two), Catch::Contains("initial states"));
}

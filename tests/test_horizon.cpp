// Bounds at any horizon (BoundsOptions::frontier, docs/horizon.md) against a brute force written
// here: every history of a policy enumerated in exact rationals, the joint P(s0, y_{0:t}, s_{t+1})
// kept, and from it H(S0 | Y_{0:t}), the genie's H(S0 | Y_{0:t}, C(S_{t+1})) and the mutual
// information I(S0; C(S_{t+1}) | Y_{0:t}) by its own formula.
#include <catch2/catch.hpp>

#include <cmath>
#include <map>
#include <vector>

#include "apx/claims/random_model.hpp"
#include "apx/engine/bounds.hpp"
#include "apx/engine/engine.hpp"
#include "apx/engine/optimum.hpp"
#include "helpers.hpp"

using namespace apx;
using namespace apx::test;

namespace {

double ln(const Rational& x) { return std::log(x.convert_to<double>()); }

// Per t = 0..T (nats): H(S0 | Y_{0:t}), the genie's H(S0 | Y_{0:t}, C(S_{t+1})) and I(S0; C | Y_{0:t}).
struct Reference {
  std::vector<double> h, genie, info;
};

class BruteForce {
 public:
  BruteForce(const Model& m, const Policy& p, std::vector<int> cls) : m_(m), p_(p), cls_(std::move(cls)) {
    nC_ = *std::max_element(cls_.begin(), cls_.end()) + 1;
  }
  Reference run(int T) {
    ref_.h.assign(T + 1, 0.0), ref_.genie.assign(T + 1, 0.0), ref_.info.assign(T + 1, 0.0);
    const int S = static_cast<int>(m_.initial_support.size()), N = m_.n_states();
    std::vector<std::vector<Rational>> F(S, std::vector<Rational>(N));
    for (int j = 0; j < S; ++j) F[j][m_.initial_support[j]] = m_.initial[m_.initial_support[j]];
    walk(F, 0, 0, T);
    return ref_;
  }

 private:
  // F(s0, x): the joint of the history so far, memory q, at step t.
  void walk(const std::vector<std::vector<Rational>>& F, int q, int t, int T) {
    const int S = static_cast<int>(F.size()), N = m_.n_states();
    for (int a = 0; a < m_.n_actions(); ++a) {
      const Rational& pa = p_.values[q][a];
      if (pa == 0) continue;
      for (int o = 0; o < m_.n_obs(); ++o) {
        // w(s0, C), u(s0) and the child f(s0, y), after (a, o)
        std::vector<std::vector<Rational>> w(S, std::vector<Rational>(nC_)), f(S, std::vector<Rational>(N));
        std::vector<Rational> u(S);
        Rational total = 0;
        for (int j = 0; j < S; ++j)
          for (int x = 0; x < N; ++x) {
            const Rational v = F[j][x] * pa * m_.emission[x][a][o];
            if (v == 0) continue;
            u[j] += v;
            total += v;
            for (int y = 0; y < N; ++y) {
              const Rational& py = m_.transition_of(a)[x][y];
              if (py == 0) continue;
              f[j][y] += v * py;
              w[j][cls_[y]] += v * py;
            }
          }
        if (total == 0) continue;
        std::vector<Rational> v(nC_);
        for (int j = 0; j < S; ++j)
          for (int c = 0; c < nC_; ++c) v[c] += w[j][c];
        for (int j = 0; j < S; ++j) {
          if (u[j] != 0) ref_.h[t] += u[j].convert_to<double>() * (ln(total) - ln(u[j]));
          for (int c = 0; c < nC_; ++c)
            if (w[j][c] != 0) {
              ref_.genie[t] += w[j][c].convert_to<double>() * (ln(v[c]) - ln(w[j][c]));
              ref_.info[t] += w[j][c].convert_to<double>() * (ln(w[j][c]) + ln(total) - ln(u[j]) - ln(v[c]));
            }
        }
        if (t < T) walk(f, p_.next[q][o], t + 1, T);
      }
    }
  }
  const Model& m_;
  const Policy& p_;
  std::vector<int> cls_;
  int nC_ = 0;
  Reference ref_;
};

std::vector<int> each_its_own(const Model& m) {
  std::vector<int> c(m.n_states());
  for (int x = 0; x < m.n_states(); ++x) c[x] = x;
  return c;
}

BoundsOptions frontier_options(int T, const std::vector<int>& cls, double max_beliefs = 1e6, double gap = 0) {
  BoundsOptions b;
  b.horizon = T;
  b.frontier = true;
  b.log2 = false;
  b.threads = 2;
  b.max_beliefs = max_beliefs;
  b.gap = gap;
  b.future_class = cls;
  return b;
}

// A random model with state 0 copied into a new last state: the copy has state 0's rows, and
// every transition into state 0 is split between the two, so they have one future law.
Model with_a_copy(const Model& base) {
  Model m = base;
  m.states.push_back(m.states[0] + "'");
  m.initial.push_back(0);
  m.emission.push_back(m.emission[0]);
  auto split = [&](std::vector<std::vector<Rational>>& P) {
    for (auto& row : P) {
      const Rational half = row[0] / 2;
      row[0] = half;
      row.push_back(half);
    }
    P.push_back(P[0]);
  };
  if (m.action_dependent())
    for (auto& P : m.transition_by_action) split(P);
  else
    split(m.transition);
  m.initial_support.clear();
  for (int x = 0; x < m.n_states(); ++x)
    if (m.initial[x] != 0) m.initial_support.push_back(x);
  return m;
}

}  // namespace

TEST_CASE("each level's bounds are H(S0 | Y_{0:t}) and the genie's, their gap I(S0; C | Y_{0:t})", "[horizon]") {
  const int T = 4;
  for (int seed = 1; seed <= scaled(12); ++seed) {
    RandomModelSpec spec;
    spec.states = 3 + seed % 2;
    spec.action_dependent = seed % 3 == 0;  // both classes
    Model m = random_model(static_cast<std::uint64_t>(seed), spec);
    if (seed % 4 == 1) m = with_a_copy(m);
    Policy p = random_policy(static_cast<std::uint64_t>(seed) + 100, m, 1, false);
    const std::vector<int> cls = seed % 2 ? future_classes(m) : each_its_own(m);
    const Reference ref = BruteForce(m, p, cls).run(T);
    const BoundsResult r = bounds_policy_entropy(m, p, frontier_options(T, cls));
    CAPTURE(seed);
    REQUIRE(r.frontier.used);
    CHECK(r.frontier.reached);
    CHECK(r.frontier.stopped == "horizon");
    REQUIRE(r.frontier.level_upper.size() == static_cast<std::size_t>(T + 1));
    const double slack = 1e-10;
    for (int t = 0; t <= T; ++t) {
      CAPTURE(t);
      // the upper end of level t is H(S0 | Y_{0:t}); the lower, the genie's (H itself at T)
      CHECK(r.frontier.level_upper[t] >= ref.h[t] - slack);
      CHECK(r.frontier.level_upper[t] <= ref.h[t] + slack);
      const double low = t == T ? ref.h[T] : ref.genie[t];
      CHECK(r.frontier.level_lower[t] <= low + slack);
      CHECK(r.frontier.level_lower[t] >= low - slack);
      // the gap is the mutual information, computed by its own formula
      if (t < T) CHECK(std::abs((ref.h[t] - ref.genie[t]) - ref.info[t]) < 1e-9);
      if (t < T) CHECK(std::abs((r.frontier.level_upper[t] - r.frontier.level_lower[t]) - ref.info[t]) < 1e-9);
      // every level's interval holds the value at the horizon
      CHECK(r.frontier.level_lower[t] <= ref.h[T] + slack);
      CHECK(ref.h[T] <= r.frontier.level_upper[t] + slack);
      // monotone: H falls with t, the genie's bound rises
      if (t > 0) CHECK(ref.h[t] <= ref.h[t - 1] + slack);
      if (t > 0 && t < T) CHECK(ref.genie[t] >= ref.genie[t - 1] - slack);
    }
    CHECK(r.lower <= ref.h[T] + slack);
    CHECK(ref.h[T] <= r.upper + slack);
  }
}

TEST_CASE("the class genie is tighter than the state genie and still a lower bound", "[horizon]") {
  for (int seed = 1; seed <= scaled(8); ++seed) {
    RandomModelSpec spec;
    spec.action_dependent = seed % 2 == 0;
    const Model m = with_a_copy(random_model(static_cast<std::uint64_t>(seed) + 40, spec));
    const std::vector<int> cls = future_classes(m);
    CAPTURE(seed);
    // the copy shares state 0's class; and nothing else merges in a random model
    CHECK(cls[m.n_states() - 1] == cls[0]);
    const Policy p = random_policy(static_cast<std::uint64_t>(seed) + 7, m, 1, false);
    const Reference by_class = BruteForce(m, p, cls).run(5), by_state = BruteForce(m, p, each_its_own(m)).run(5);
    for (int t = 0; t < 5; ++t) {
      CHECK(by_class.genie[t] >= by_state.genie[t] - 1e-12);
      CHECK(by_class.genie[t] <= by_class.h[5] + 1e-12);
    }
  }
}

TEST_CASE("states of one future class have one law of observations", "[horizon]") {
  for (int seed = 1; seed <= scaled(10); ++seed) {
    RandomModelSpec spec;
    spec.action_dependent = seed % 2 == 1;
    spec.observations = 2;
    const Model m = with_a_copy(random_model(static_cast<std::uint64_t>(seed) + 70, spec));
    const std::vector<int> cls = future_classes(m);
    // P(w | x) for every action-observation word w of length <= 3, by the sequence probability
    // from x (as a point start): equal within a class
    for (int x = 0; x < m.n_states(); ++x)
      for (int y = x + 1; y < m.n_states(); ++y) {
        if (cls[x] != cls[y]) continue;
        Model mx = m, my = m;
        mx.initial.assign(m.n_states(), 0), my.initial.assign(m.n_states(), 0);
        mx.initial[x] = 1, my.initial[y] = 1;
        mx.initial_support = {x}, my.initial_support = {y};
        for (int len = 1; len <= 3; ++len) {
          std::vector<int> word(2 * len, 0);
          for (int code = 0; code < std::pow(m.n_actions() * m.n_obs(), len); ++code) {
            std::vector<int> acts, obs;
            for (int k = 0, c = code; k < len; ++k, c /= m.n_actions() * m.n_obs()) {
              acts.push_back(c % (m.n_actions() * m.n_obs()) / m.n_obs());
              obs.push_back(c % m.n_obs());
            }
            CHECK(sequence_probability(mx, acts, obs) == sequence_probability(my, acts, obs));
          }
        }
      }
  }
}

TEST_CASE("cut-offs and budgets never leave the value outside", "[horizon]") {
  for (int seed = 1; seed <= scaled(10); ++seed) {
    RandomModelSpec spec;
    spec.states = 4;
    spec.observations = 3;
    spec.action_dependent = seed % 2 == 0;
    const Model m = random_model(static_cast<std::uint64_t>(seed) + 200, spec);
    const Policy p = random_policy(static_cast<std::uint64_t>(seed) + 300, m, 1, false);
    const std::vector<int> cls = future_classes(m);
    const Reference ref = BruteForce(m, p, cls).run(5);
    CAPTURE(seed);
    // a tiny budget (nodes left unexpanded, levels stopped), and a coarse gap target
    for (const auto& [beliefs, gap] : {std::pair{4.0, 0.0}, {12.0, 0.0}, {1e6, 0.05}, {30.0, 0.02}}) {
      CAPTURE(beliefs, gap);
      for (int T : {3, 5}) {
        const BoundsResult r = bounds_policy_entropy(m, p, frontier_options(T, cls, beliefs, gap));
        CHECK(r.lower <= ref.h[T] + 1e-10);
        CHECK(ref.h[T] <= r.upper + 1e-10);
        if (gap > 0 && r.frontier.stopped == "gap") CHECK(r.upper - r.lower <= gap);
        if (beliefs < 20) CHECK((r.frontier.depth < T || r.frontier.unexpanded > 0));  // the budget cut something
      }
    }
  }
}

TEST_CASE("the infinite horizon against closed forms", "[horizon]") {
  // reset-erasure: H(S0 | Y_{0:T}) = (1/7)(1 - (3/10)^T) + (3/4)^T (2/5)^(T+1) bits, to 1/7;
  // erasure: (2/5)^(T+1) log2 3, to 0
  for (const auto& [name, limit] : {std::pair{"reset-erasure", 1.0 / 7}, {"erasure", 0.0}}) {
    const Model m = load_model(model_path(std::string(name) + ".json"));
    const Policy p = load_policy(model_path(std::string(name) + "-policy.json"), m);
    for (double gap : {1e-3, 1e-6, 1e-9}) {
      EngineOptions o = options(kInfiniteHorizon, Arithmetic::Interval, Mode::Bounds, 2);
      o.gap = gap;
      const EngineResult r = evaluate(m, p, o);
      CAPTURE(name, gap);
      REQUIRE(r.frontier.used);
      CHECK(r.frontier.stopped == "gap");
      CHECK(r.entropy.lo <= limit);
      CHECK(limit <= r.entropy.hi);
      CHECK(r.entropy.width() <= gap);
      CHECK(r.gradient.empty());
    }
  }
  // the finite closed form: at T = 3 the level bounds hold 749/5000 bits
  const Model m = load_model(model_path("reset-erasure.json"));
  const Policy p = load_policy(model_path("reset-erasure-policy.json"), m);
  BoundsOptions b = frontier_options(3, future_classes(m));
  b.log2 = true;
  const BoundsResult r = bounds_policy_entropy(m, p, b);
  CHECK(r.lower <= 0.1498);
  CHECK(0.1498 <= r.upper);
  CHECK(r.upper - r.lower < 1e-12);
}

TEST_CASE("bounds at any horizon refuse what they do not compute", "[horizon]") {
  const Model m = load_model(model_path("memory2.json"));
  const Policy p = load_policy(model_path("memory2-policy.json"), m);
  BoundsOptions b = frontier_options(5, {});
  b.gradient = true;
  CHECK_THROWS_WITH(bounds_policy_entropy(m, p, b), Catch::Contains("H alone"));
  EngineOptions o = options(kInfiniteHorizon, Arithmetic::Exact, Mode::Tree);
  CHECK_THROWS_WITH(evaluate(m, p, o), Catch::Contains("bounds mode alone"));
  o = options(kInfiniteHorizon, Arithmetic::Interval, Mode::Bounds);
  o.gap = -1;
  CHECK_THROWS_WITH(evaluate(m, p, o), Catch::Contains("gap"));
}

TEST_CASE("the optimum past what fits: the genie's optimum below, a shorter optimum above", "[horizon]") {
  int bounded = 0, with_policy = 0;
  for (int seed = 1; seed <= scaled(8); ++seed) {
    RandomModelSpec spec;
    spec.states = 3;
    spec.observations = 2 + seed % 2;
    spec.action_dependent = seed % 2 == 0;
    const Model m = random_model(static_cast<std::uint64_t>(seed) + 500, spec);
    const int T = 5;
    OptimumOptions exact;
    exact.horizon = T;
    exact.arithmetic = Arithmetic::Exact;
    const OptimumResult truth = optimize(m, exact);
    CAPTURE(seed);
    for (double beliefs : {3.0, 10.0, 40.0}) {
      OptimumOptions o;
      o.horizon = T;
      o.arithmetic = Arithmetic::Interval;
      o.max_beliefs = beliefs;
      const OptimumResult r = optimize(m, o);
      CAPTURE(beliefs, r.bounded_from);
      if (r.bounded_from < 0) continue;  // it fitted
      ++bounded;
      CHECK(r.bounded_from < T);
      CHECK(lower_q(r.optimum) <= upper_q(truth.optimum));
      CHECK(lower_q(truth.optimum) <= upper_q(r.optimum));
      REQUIRE(r.notes.size() == 1);
      CHECK_THAT(r.notes[0], Catch::Contains("bounding the optimum from horizon"));
      // the policy written out attains the upper end at the horizon asked
      if (r.policy.n_memory() > 0) {
        ++with_policy;
        EngineOptions e = options(T, Arithmetic::Exact, Mode::Tree);
        e.gradient = false;
        const EngineResult h = evaluate(m, r.policy, e);
        CHECK(upper_q(h.entropy) <= upper_q(r.optimum));
        CHECK(lower_q(truth.optimum) <= upper_q(h.entropy));
      }
    }
  }
  CHECK(bounded > 0);
  CHECK(with_policy > 0);
  // the infinite horizon: below every finite optimum's upper end
  const Model m = load_model(model_path("reset-erasure.json"));
  OptimumOptions o;
  o.horizon = kInfiniteHorizon;
  o.arithmetic = Arithmetic::Interval;
  const OptimumResult r = optimize(m, o);
  CHECK(r.bounded_from >= 8);
  CHECK(lower_q(r.optimum) <= Rational(1, 7));  // one action: the optimum is the policy's H, 1/7 in the limit
  CHECK(Rational(1, 7) <= upper_q(r.optimum));
}

// The global optimum by backward induction over beliefs: against brute force over every
// deterministic history-dependent policy, against the engine's value of the policy it writes,
// and double against exact.
#include <catch2/catch.hpp>

#include <mpfr.h>

#include <cmath>
#include <limits>
#include <nlohmann/json.hpp>

#include "apx/engine/bounds.hpp"
#include "apx/numbers/directed.hpp"
#include "apx/common/error.hpp"
#include "apx/engine/optimum.hpp"
#include "apx/claims/random_model.hpp"
#include "helpers.hpp"

using namespace apx;
using namespace apx::test;

namespace {
EngineResult value_of(const Model& m, const Policy& p, int T) {
  EngineOptions o = options(T, Arithmetic::Exact, Mode::Tree);
  o.gradient = false;
  return evaluate(m, p, o);
}
}  // namespace

TEST_CASE("the induction's optimum equals the best of all deterministic policies (brute force)", "[optimum]") {
  // the paper's class, and general POMDPs (transitions that depend on the action: the belief
  // update uses T_a; the engine that values each policy is checked by brute force over state
  // paths in test_bruteforce.cpp)
  int compared = 0, general = 0;
  for (std::uint64_t seed = 1; seed <= 28; ++seed) {
    RandomModelSpec spec{2 + static_cast<int>(seed % 2), 2, 2, 0.3, 6};
    spec.action_dependent = seed > 14;
    Model m = random_model(seed, spec);
    general += m.action_dependent();
    for (int T : {1, 2}) {
      OptimumOptions oo;
      oo.horizon = T;
      OptimumResult r = optimize(m, oo);
      // every deterministic policy over the observation histories of length <= T
      Policy p = empty_policy(m, T);
      p.param = Parameterization::Probabilities;
      const int n = p.n_memory(), A = m.n_actions();
      long long total = 1;
      for (int i = 0; i < n; ++i) total *= A;
      Rational best_upper = 1000;
      Enclosure best;
      for (long long code = 0; code < total; ++code) {
        long long c = code;
        p.values.assign(n, std::vector<Rational>(A, Rational(0)));
        for (int q = 0; q < n; ++q, c /= A) p.values[q][c % A] = 1;
        EngineResult e = value_of(m, p, T);
        CHECK(upper_q(e.entropy) >= lower_q(r.optimum));  // no policy beats the optimum
        if (upper_q(e.entropy) < best_upper) {
          best_upper = upper_q(e.entropy);
          best = e.entropy;
        }
      }
      INFO("seed " << seed << " T=" << T << ": optimum [" << r.optimum.lower << ", " << r.optimum.upper << "], best "
                   << best.lower);
      CHECK(overlaps(best, r.optimum));  // and the best one attains it
      // the written policy attains it too
      REQUIRE(r.policy.n_memory() == n);
      CHECK(overlaps(value_of(m, r.policy, T).entropy, r.optimum));
      ++compared;
    }
  }
  CHECK(compared == 56);
  CHECK(general >= 12);
}

TEST_CASE("optimum: double agrees with exact, is below every embedded policy, and counts beliefs", "[optimum]") {
  for (const char* name : {"memory2", "erasure", "two-sensors", "binary-symmetric", "reset-erasure"}) {
    Model m = load_model(model_path(std::string(name) + ".json"));
    Policy p = load_policy(model_path(std::string(name) + "-policy.json"), m);
    for (int T : {0, 2, 3}) {
      OptimumOptions oo;
      oo.horizon = T;
      OptimumResult ex = optimize(m, oo);
      oo.arithmetic = Arithmetic::Double;
      OptimumResult db = optimize(m, oo);
      INFO(name << " T=" << T);
      CHECK(ex.arithmetic == "exact");
      CHECK(db.arithmetic == "double");
      CHECK(std::abs(ex.optimum.lo - db.optimum.lo) < 1e-12);
      CHECK(ex.beliefs_per_step.size() == static_cast<std::size_t>(T + 1));
      CHECK(ex.beliefs_per_step[0] == 1);
      CHECK(ex.optimum.width() < 1e-30);
      CHECK(lower_q(ex.optimum) <= upper_q(value_of(m, p, T).entropy));
      CHECK(overlaps(value_of(m, ex.policy, T).entropy, ex.optimum));
    }
  }
  // prop1's proof HMM: one look resolves the state
  Model m = load_model(model_path("prop1.json"));
  OptimumOptions oo;
  oo.horizon = 2;
  CHECK(optimize(m, oo).optimum.hi < 1e-30);
}

TEST_CASE("optimum: too many beliefs are refused with the horizon that fits", "[optimum]") {
  Model m = load_model(model_path("memory2.json"));
  OptimumOptions oo;
  oo.horizon = 4;
  oo.max_beliefs = 50;
  CHECK_THROWS_WITH(optimize(m, oo), Catch::Contains("horizon 2 fits"));
}

TEST_CASE("optimum: two actions of exactly the same value are ties; a strictly better one is not", "[optimum]") {
  // a static binary state; look-1 reads it with error 1/10, look-2 is a second such sensor, or blind
  auto sensors = [](bool identical) {
    const std::string second = identical ? R"({"x": "9/10", "y": "1/10"})" : R"({"n": "1"})";
    const std::string second_b = identical ? R"({"x": "1/10", "y": "9/10"})" : R"({"n": "1"})";
    return model_from_json(nlohmann::json::parse(R"({"format": "apx-model/1", "states": ["a", "b"],
      "observations": ["x", "y", "n"], "actions": ["look-1", "look-2"], "initial": {"a": "1/2", "b": "1/2"},
      "transition": {"a": {"a": "1"}, "b": {"b": "1"}},
      "emission": {"a": {"look-1": {"x": "9/10", "y": "1/10"}, "look-2": )" + second + R"(},
                   "b": {"look-1": {"x": "1/10", "y": "9/10"}, "look-2": )" + second_b + "}}}"),
                           "(two sensors)");
  };
  for (int T : {0, 2}) {
    OptimumOptions oo;
    oo.horizon = T;
    INFO("T = " << T);
    CHECK(optimize(sensors(true), oo).ties);  // either sensor is optimal at every belief
    CHECK_FALSE(optimize(sensors(false), oo).ties);  // the blind sensor is worse at every belief
  }
}

TEST_CASE("memory-K search: K = T reaches the global optimum, smaller K never beats it", "[optimum]") {
  for (std::uint64_t seed = 20; seed <= 26; ++seed) {
    RandomModelSpec spec{2 + static_cast<int>(seed % 2), 2, 2, 0.3, 6};
    Model m = random_model(seed, spec);
    OptimumOptions oo;
    oo.horizon = 2;
    OptimumResult g = optimize(m, oo);
    MemoryOptimum k0 = best_deterministic_memory_policy(m, 0, 2);
    MemoryOptimum k2 = best_deterministic_memory_policy(m, 2, 2);
    INFO("seed " << seed);
    CHECK(k0.policies == 2);
    CHECK(k2.policies == 128);
    CHECK(upper_q(k0.best) >= lower_q(g.optimum));
    CHECK(overlaps(k2.best, g.optimum));
  }
  Model m = load_model(model_path("memory2.json"));
  CHECK_THROWS_WITH(best_deterministic_memory_policy(m, 2, 3), Catch::Contains("a smaller K or model fits"));
}

TEST_CASE("optimum, interval: encloses the exact optimum, and its policy's exact value lies in the enclosure", "[optimum][threads]") {
  int compared = 0, general = 0;
  for (std::uint64_t seed = 31; seed <= 54; ++seed) {
    RandomModelSpec spec{2 + static_cast<int>(seed % 3), 2 + static_cast<int>(seed % 2), 2, 0.3, 6};
    spec.action_dependent = seed > 42;  // general POMDPs too
    Model m = random_model(seed, spec);
    general += m.action_dependent();
    for (int T : {0, 1, 2, 3}) {
      OptimumOptions oo;
      oo.horizon = T;
      OptimumResult ex = optimize(m, oo);
      oo.arithmetic = Arithmetic::Interval;
      OptimumResult iv = optimize(m, oo);
      INFO("seed " << seed << " T=" << T << ": exact [" << ex.optimum.lower << ", " << ex.optimum.upper << "], interval ["
                   << iv.optimum.lower << ", " << iv.optimum.upper << "]");
      CHECK(iv.arithmetic == "interval");
      CHECK(lower_q(iv.optimum) <= lower_q(ex.optimum));
      CHECK(upper_q(ex.optimum) <= upper_q(iv.optimum));
      CHECK(iv.optimum.width() < 1e-12);
      CHECK(iv.beliefs_per_step.size() == static_cast<std::size_t>(T + 1));
      CHECK(iv.beliefs_per_step == ex.beliefs_per_step);  // the grid merges what exact equality merges
      // the upper induction's choices form a policy whose value is at most its bound
      REQUIRE(iv.policy.n_memory() > 0);
      Enclosure v = value_of(m, iv.policy, T).entropy;
      CHECK(lower_q(iv.optimum) <= lower_q(v));
      CHECK(upper_q(v) <= upper_q(iv.optimum));
      // one thread or two: the same bounds
      oo.threads = 1;
      OptimumResult one = optimize(m, oo);
      CHECK(one.optimum.lower == iv.optimum.lower);
      CHECK(one.optimum.upper == iv.optimum.upper);
      ++compared;
    }
  }
  CHECK(compared == 96);
  CHECK(general >= 10);
}

TEST_CASE("optimum, interval: the grid world at T=4 encloses the exact optimum, and double lies inside", "[optimum]") {
  Model m = load_model(model_path("gridworld.json"));
  OptimumOptions oo;
  oo.horizon = 4;
  OptimumResult ex = optimize(m, oo);
  oo.arithmetic = Arithmetic::Interval;
  OptimumResult iv = optimize(m, oo);
  oo.arithmetic = Arithmetic::Double;
  OptimumResult db = optimize(m, oo);
  INFO("exact [" << ex.optimum.lower << ", " << ex.optimum.upper << "], interval [" << iv.optimum.lower << ", "
                 << iv.optimum.upper << "], double " << db.optimum.lower);
  CHECK(lower_q(iv.optimum) <= lower_q(ex.optimum));
  CHECK(upper_q(ex.optimum) <= upper_q(iv.optimum));
  CHECK(iv.optimum.width() < 1e-13);
  CHECK(std::abs(db.optimum.lo - ex.optimum.lo) < 1e-13);
  CHECK(iv.beliefs_per_step == std::vector<std::uint64_t>{1, 1, 7, 38, 231});
}

TEST_CASE("the bounds induction's logarithm encloses MPFR's, within a few ulps", "[optimum]") {
  mpfr_t ref;
  mpfr_init2(ref, 256);
  std::uint64_t state = 7;
  int checked = 0;
  auto check = [&](double x) {
    auto [lo, hi] = directed_log(x);
    mpfr_set_d(ref, x, MPFR_RNDN);
    mpfr_log(ref, ref, MPFR_RNDN);
    INFO("x = " << x << ": [" << lo << ", " << hi << "]");
    CHECK(mpfr_cmp_d(ref, lo) >= 0);
    CHECK(mpfr_cmp_d(ref, hi) <= 0);
    const double mag = std::max(std::abs(lo), std::abs(hi));
    CHECK(hi - lo <= 8 * std::numeric_limits<double>::epsilon() * std::max(mag, 1.0));
    ++checked;
  };
  for (double x : {1.0, 2.0, 0.5, 1.0 + 0x1p-52, 2.0 - 0x1p-52, 1.0 + 1.0 / 256, 1.0 + 255.0 / 256, 0x1p-1074, 0x1p-1022,
                   1e-300, 1e300, std::numeric_limits<double>::max(), 0.9, 0.1, 3.0})
    check(x);
  for (int i = 0; i < 20000; ++i) {
    state = state * 6364136223846793005ull + 1442695040888963407ull;
    const double mant = 1.0 + static_cast<double>(state >> 12) * 0x1p-52;
    const int e = static_cast<int>((state >> 3) % 200) - 100;
    check(std::ldexp(mant, e));
  }
  mpfr_clear(ref);
  CHECK(checked == 20015);
  CHECK_THROWS(directed_log(0.0));
}

TEST_CASE("optimum, interval: the walked table rows are the extracted policy's reachable rows", "[optimum]") {
  Model m = load_model(model_path("gridworld.json"));
  for (int T : {0, 1, 3, 5}) {
    BoundsOptions o;
    o.horizon = T;
    BoundsResult full = bounds_optimum(m, o);
    o.max_policy_histories = 0;  // force the walk
    BoundsResult walked = bounds_optimum(m, o);
    INFO("T=" << T);
    REQUIRE(full.policy.n_memory() > 0);
    CHECK(walked.policy.n_memory() == 0);
    std::vector<std::pair<std::vector<int>, int>> rows;
    for (int q = 0; q < full.policy.n_memory(); ++q)
      if (full.reachable[q])
        for (int a = 0; a < m.n_actions(); ++a)
          if (full.policy.values[q][a] == 1) rows.emplace_back(full.policy.histories[q], a);
    std::sort(rows.begin(), rows.end());
    CHECK(rows == walked.table_rows);
    CHECK(walked.lower == full.lower);
    CHECK(walked.upper == full.upper);
  }
}

TEST_CASE("optimum, interval: a refusal in either pass is reported as such, not as an interruption, and bounded from", "[optimum][threads]") {
  Model m = load_model(model_path("gridworld.json"));
  for (int threads : {1, 2}) {
    OptimumOptions oo;
    oo.horizon = 7;
    oo.arithmetic = Arithmetic::Interval;
    oo.threads = threads;
    oo.max_beliefs = 1000;
    INFO("threads " << threads);
    // the refusal reaches the caller as a refusal (not as the sibling pass's interruption), so
    // the optimum is bounded from the horizon it names
    const OptimumResult bounded = optimize(m, oo);
    CHECK(bounded.bounded_from == 5);
    REQUIRE(bounded.notes.size() == 1);
    CHECK_THAT(bounded.notes[0], Catch::Contains("horizon 5 fits"));
    oo.max_beliefs = 5e6;  // and the next run is not left interrupted
    const OptimumResult full = optimize(m, oo);
    CHECK(full.bounded_from == -1);
    CHECK(full.optimum.lo > 0.14);
    CHECK(bounded.optimum.lo <= full.optimum.lo);
    CHECK(full.optimum.hi <= bounded.optimum.hi);
  }
}

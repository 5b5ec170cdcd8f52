// Tree and merged modes and thread counts must agree (the arithmetics: test_arithmetic.cpp).
#include <catch2/catch.hpp>

#include "apx/common/error.hpp"
#include "apx/model/importers.hpp"
#include "apx/claims/random_model.hpp"
#include "catch_checks.hpp"
#include "helpers.hpp"

using namespace apx;
using namespace apx::test;

namespace {
void require_same(const EngineResult& a, const EngineResult& b, const std::string& what) {
  INFO(what);
  CHECK(a.sequences == b.sequences);
  CHECK(a.entropy.lower == b.entropy.lower);
  CHECK(a.entropy.upper == b.entropy.upper);
  REQUIRE(a.gradient.size() == b.gradient.size());
  for (std::size_t i = 0; i < a.gradient.size(); ++i) {
    CHECK(a.gradient[i].lower == b.gradient[i].lower);
    CHECK(a.gradient[i].upper == b.gradient[i].upper);
  }
  REQUIRE(a.hessian.size() == b.hessian.size());
  for (std::size_t i = 0; i < a.hessian.size(); ++i) {
    CHECK(a.hessian[i].lower == b.hessian[i].lower);
    CHECK(a.hessian[i].upper == b.hessian[i].upper);
  }
}
}  // namespace

TEST_CASE("tree and merged modes enclose the same values; merging reduces the work", "[modes]") {
  for (std::uint64_t seed = 1; seed <= 12; ++seed) {
    RandomModelSpec spec{2 + static_cast<int>(seed % 2), 2 + static_cast<int>(seed % 3 == 0), 1 + static_cast<int>(seed % 3), 0.3, 6};
    Model m = random_model(seed, spec);
    Policy p = random_policy(seed, m, static_cast<int>(seed % 3), false);
    int T = 2 + static_cast<int>(seed % 2);
    EngineResult tree = evaluate(m, p, options(T, Arithmetic::Exact, Mode::Tree, 1, true));
    EngineResult merged = evaluate(m, p, options(T, Arithmetic::Exact, Mode::Merged, 1, true));
    require_overlap(tree, merged, "seed " + std::to_string(seed));
    CHECK(tree.entropy.width() < 1e-30);
    CHECK(merged.entropy.width() < 1e-30);
  }
}

TEST_CASE("merging collapses a static, noiseless model to few classes", "[modes]") {
  // erasure: the state is revealed or not; histories with the same posterior merge.
  Model m = load_model(model_path("erasure.json"));
  Policy p = load_policy(model_path("erasure-policy.json"), m);
  EngineResult tree = evaluate(m, p, options(6, Arithmetic::Exact, Mode::Tree));
  EngineResult merged = evaluate(m, p, options(6, Arithmetic::Exact, Mode::Merged));
  CHECK(tree.sequences == merged.sequences);
  CHECK(merged.classes * 5 < tree.classes);  // measured: 29 classes against 284 nodes
  CHECK(overlaps(tree.entropy, merged.entropy));
}

TEMPLATE_TEST_CASE("1 and 2 threads give identical results in every arithmetic and mode", "[modes][threads]", ExactRun, IntervalRun,
                   MpfiRun, DoubleRun) {
  // the paper's class and general POMDPs (transitions that depend on the action: tiger, imported)
  const std::vector<std::pair<const char*, const char*>> cases = {
      {"memory2.json", "memory2-policy.json"}, {"memory2.json", "memory2-logits.json"},
      {"tiger.json", "tiger-policy.json"}, {"tiger-reset.json", "tiger-reset-policy.json"}};
  for (const auto& [mf, pf] : cases) {
    Model m = load_model(model_path(mf));
    Policy p = load_policy(model_path(pf), m);
    if (TestType::kind == Arithmetic::Exact && !p.has_rational_probabilities()) continue;
    for (Mode mode : {Mode::Tree, Mode::Merged}) {
      EngineResult one = evaluate(m, p, run_options<TestType>(3, mode, 1, true));
      EngineResult two = evaluate(m, p, run_options<TestType>(3, mode, 2, true));
      CHECK(one.precision_bits == (TestType::kind == Arithmetic::Double ? 53 : TestType::bits));
      require_same(one, two, std::string(pf) + " " + arithmetic_name(TestType::kind) + (mode == Mode::Tree ? " tree" : " merged"));
    }
  }
}

TEST_CASE("interval forward vectors merge exactly the classes that exact rationals merge", "[modes]") {
  // With derivative jets (mixed signs) the filter (fingerprint mod p, overlapping intervals)
  // proposes and exact rationals decide.
  for (const char* name : {"erasure", "memory2", "reset-erasure", "two-sensors"}) {
    Model m = load_model(model_path(std::string(name) + ".json"));
    Policy p = load_policy(model_path(std::string(name) + "-policy.json"), m);
    for (int T : {2, 4}) {
      EngineResult ex = evaluate(m, p, options(T, Arithmetic::Exact, Mode::Merged));
      EngineOptions io = options(T, Arithmetic::Interval, Mode::Merged);
      io.derivatives = Derivatives::Jets;
      EngineResult iv = evaluate(m, p, io);
      EngineOptions mo = io;
      mo.precision_bits = 128;
      EngineResult mp = evaluate(m, p, mo);
      INFO(name << " T=" << T);
      CHECK(iv.classes == ex.classes);
      CHECK(mp.classes == ex.classes);
      CHECK(iv.exact_merge_checks > 0);
      CHECK(ex.exact_merge_checks == 0);  // exact mode compares the rationals directly
      CHECK(overlaps(ex.entropy, iv.entropy));
      CHECK(overlaps(ex.entropy, mp.entropy));
      for (std::size_t i = 0; i < ex.gradient.size(); ++i) CHECK(overlaps(ex.gradient[i], iv.gradient[i]));
    }
  }
}

TEST_CASE("with the score path's count masses, interval merged mode merges by hull, the same classes as exact", "[modes]") {
  // Count masses are nonnegative, so a class may hold the hull of its vectors (no exact test);
  // the classes are the fingerprints', which are the exact ones on these models.
  for (const char* name : {"erasure", "memory2", "reset-erasure", "two-sensors"}) {
    Model m = load_model(model_path(std::string(name) + ".json"));
    Policy p = load_policy(model_path(std::string(name) + "-policy.json"), m);
    for (int T : {2, 4}) {
      EngineOptions eo = options(T, Arithmetic::Exact, Mode::Merged, 1, true);
      const EngineResult ex = evaluate(m, p, eo);
      for (int bits : {53, 128}) {
        EngineOptions io = options(T, Arithmetic::Interval, Mode::Merged, 1, true);
        io.precision_bits = bits;
        const EngineResult iv = evaluate(m, p, io);
        INFO(name << " T=" << T << " bits " << bits);
        CHECK(iv.derivatives == "score");
        CHECK(iv.classes == ex.classes);
        CHECK(iv.exact_merge_checks == 0);
        CHECK(iv.hull_merges > 0);
        CHECK(overlaps(ex.entropy, iv.entropy));
        for (std::size_t i = 0; i < ex.gradient.size(); ++i) CHECK(overlaps(ex.gradient[i], iv.gradient[i]));
        for (std::size_t i = 0; i < ex.hessian.size(); ++i) CHECK(overlaps(ex.hessian[i], iv.hessian[i]));
      }
    }
  }
}

TEST_CASE("auto mode merges where merging pays and walks the tree where it does not", "[modes]") {
  Model er = load_model(model_path("erasure.json"));
  Policy ep = load_policy(model_path("erasure-policy.json"), er);
  EngineOptions o = options(8, Arithmetic::Exact, Mode::Auto);
  EngineResult r = evaluate(er, ep, o);
  CHECK(r.mode == "merged");
  Model m = load_model(model_path("memory2.json"));
  Policy p = load_policy(model_path("memory2-policy.json"), m);
  EngineResult small = evaluate(m, p, options(1, Arithmetic::Exact, Mode::Auto));
  CHECK(small.mode == "tree");
  EngineResult tree = evaluate(m, p, options(1, Arithmetic::Exact, Mode::Tree));
  CHECK(small.entropy.lower == tree.entropy.lower);
}

TEST_CASE("H alone: interval classes hold the hull of what they merge, and still enclose the exact value", "[modes]") {
  for (const char* name : {"erasure", "memory2", "reset-erasure", "two-sensors", "binary-symmetric"}) {
    Model m = load_model(model_path(std::string(name) + ".json"));
    Policy p = load_policy(model_path(std::string(name) + "-policy.json"), m);
    for (int T : {2, 4}) {
      EngineOptions eo = options(T, Arithmetic::Exact, Mode::Merged);
      eo.gradient = false;
      EngineResult ex = evaluate(m, p, eo);
      for (int bits : {53, 128}) {
        EngineOptions io = options(T, Arithmetic::Interval, Mode::Merged);
        io.gradient = false;
        io.precision_bits = bits;
        EngineResult iv = evaluate(m, p, io);
        INFO(name << " T=" << T << " bits " << bits);
        CHECK(iv.classes == ex.classes);     // the fingerprint proposes the merges exact mode makes
        CHECK(iv.exact_merge_checks == 0);   // none is tested in rationals
        CHECK(lower_q(iv.entropy) <= lower_q(ex.entropy));
        CHECK(upper_q(ex.entropy) <= upper_q(iv.entropy));
        if (ex.classes < static_cast<std::uint64_t>(std::stod(ex.sequences))) CHECK(iv.hull_merges > 0);
      }
    }
  }
  // random models with logit policies: against the exact-checked interval run with the gradient
  for (std::uint64_t seed = 1; seed <= 8; ++seed) {
    RandomModelSpec spec{2 + static_cast<int>(seed % 2), 2, 2, 0.3, 6};
    Model m = random_model(seed, spec);
    Policy p = random_policy(seed, m, static_cast<int>(seed % 3), true);
    EngineOptions io = options(3, Arithmetic::Interval, Mode::Merged);
    EngineResult checked = evaluate(m, p, io);
    io.gradient = false;
    EngineResult hull = evaluate(m, p, io);
    INFO("seed " << seed);
    CHECK(overlaps(checked.entropy, hull.entropy));
    CHECK(hull.classes == checked.classes);
  }
}

TEST_CASE("certified pruning: the widened enclosures contain the full values", "[modes]") {
  Model m = load_model(model_path("memory2.json"));
  Policy p = load_policy(model_path("memory2-logits.json"), m);
  const int T = 5;
  EngineResult full = evaluate(m, p, options(T, Arithmetic::Interval, Mode::Merged));
  for (double eps : {1e-6, 1e-3, 3e-2}) {
    EngineOptions o = options(T, Arithmetic::Interval, Mode::Merged);
    o.prune_mass = eps;
    EngineResult pr = evaluate(m, p, o);
    INFO("prune " << eps);
    CHECK(pr.pruned_mass > 0);
    CHECK(pr.pruned_mass <= eps);
    CHECK(pr.classes < full.classes);
    CHECK(lower_q(pr.entropy) <= lower_q(full.entropy));
    CHECK(upper_q(full.entropy) <= upper_q(pr.entropy));
    CHECK(pr.entropy.width() >= pr.pruned_mass * std::log2(3.0) * 0.999);  // the bound is included
    for (std::size_t i = 0; i < full.gradient.size(); ++i) {
      CHECK(lower_q(pr.gradient[i]) <= lower_q(full.gradient[i]));
      CHECK(upper_q(full.gradient[i]) <= upper_q(pr.gradient[i]));
    }
  }
  // pruning is refused where it has no meaning or no bound
  EngineOptions bad = options(T, Arithmetic::Exact, Mode::Merged);
  bad.prune_mass = 1e-3;
  Policy rational = load_policy(model_path("memory2-policy.json"), m);
  CHECK_THROWS_WITH(evaluate(m, rational, bad), Catch::Contains("option prune_mass"));
  bad = options(T, Arithmetic::Interval, Mode::Merged, 1, true);
  bad.prune_mass = 1e-3;
  CHECK_THROWS_WITH(evaluate(m, p, bad), Catch::Contains("Hessian"));
}

TEST_CASE("auto mode's plan: from counts, the same under any thread count; a plan never refuses", "[modes]") {
  Model m = load_model(model_path("memory2.json"));
  Policy p = load_policy(model_path("memory2-policy.json"), m);
  EngineOptions o = options(6, Arithmetic::Exact, Mode::Auto);
  const ModePlan roomy = plan_mode(m, p, o);
  CHECK(roomy.fits);
  o.threads = 2;
  o.max_seconds = 1e-9;  // a wall-clock limit is no planning input
  const ModePlan again = plan_mode(m, p, o);
  CHECK(again.mode == roomy.mode);
  CHECK(again.fits);
  CHECK(again.probe_horizon == roomy.probe_horizon);
  CHECK(again.projected_classes == roomy.projected_classes);
  CHECK(again.projected_work == roomy.projected_work);
  o.max_seconds = 0;
  o.mode = Mode::Merged;
  o.max_work = 50;  // fewer classes than the run builds
  const ModePlan tight = plan_mode(m, p, o);
  CHECK_FALSE(tight.fits);
  CHECK_THAT(tight.over, Catch::Contains("{max_work}"));
  // evaluate() runs it under the live guard, which counts the classes built
  CHECK_THROWS_AS(evaluate(m, p, o), WorkRefused);
  CHECK_THROWS_WITH(evaluate(m, p, o), Catch::Contains("built more than 50 classes") && Catch::Contains("mode = bounds"));
  o.mode = Mode::Tree;  // an explicit mode keeps that mode; a tree is planned from its exact node count
  CHECK(plan_mode(m, p, o).mode == Mode::Tree);
  CHECK_FALSE(plan_mode(m, p, o).fits);
  CHECK_FALSE(plan_mode(m, p, o).probed);
}

TEST_CASE("auto mode's plan: the projected classes against those the run builds", "[modes]") {
  // Embedded models and published files (the imported ones alternate observing and acting
  // steps); probed and projected as the plan does, then run in full. The projection errs long
  // where growth slows; short, where growth speeds up, by at most the factor checked here.
  struct Case {
    Model m;
    Policy p;
    int T;
  };
  std::vector<Case> cases;
  auto embedded = [&](const std::string& model, const std::string& policy, int T) {
    Model m = load_model(model_path(model));
    cases.push_back({m, load_policy(model_path(policy), m), T});
  };
  embedded("memory2.json", "memory2-policy.json", 6);
  embedded("two-sensors.json", "two-sensors-policy.json", 8);
  embedded("tiger-reset.json", "tiger-reset-policy.json", 7);
  embedded("concert.json", "concert-policy.json", 9);
  for (const char* name : {"network.POMDP", "4x3.95.POMDP", "cheese.95.POMDP", "shuttle.95.POMDP"}) {
    ImportReport report;
    ImportOptions normal;
    normal.normalize = true;
    Model m = import_cassandra(shared_path(std::string("data/pomdp/") + name), normal, report);
    cases.push_back({m, uniform_probabilities(m), 8});
  }
  {  // the grid world with the published final policy (logits: double intervals)
    Model m = load_model(model_path("gridworld.json"));
    cases.push_back({m, load_policy(shared_path("data/published-final-policy.json"), m), 6});
  }
  for (const Case& c : cases) {
    const bool exact = c.p.has_rational_probabilities();
    EngineOptions o = options(c.T, exact ? Arithmetic::Exact : Arithmetic::Interval, Mode::Merged);
    o.precision_bits = 53;
    o.gradient = false;
    const ModePlan plan = plan_mode(c.m, c.p, o);
    const EngineResult r = evaluate(c.m, c.p, o);
    INFO(c.m.n_states() << " states, T=" << c.T << ": projected " << plan.projected_classes << " classes (probe to horizon "
                        << plan.probe_horizon << "), built " << r.classes);
    CHECK(plan.probed);
    CHECK(plan.projected_classes >= static_cast<double>(r.classes) / 2);
    CHECK(plan.projected_classes <= static_cast<double>(r.classes) * 8);
  }
}

TEST_CASE("the wall-clock limit stops a run as it goes, and only it", "[modes]") {
  Model m = load_model(model_path("memory2.json"));
  Policy p = load_policy(model_path("memory2-policy.json"), m);
  // a run of hours at any speed: the limit, not a projection, ends it
  EngineOptions o = options(40, Arithmetic::Exact, Mode::Merged);
  o.max_work = 1e15;
  o.max_seconds = 0.5;
  CHECK_THROWS_AS(evaluate(m, p, o), TimeLimitReached);
  CHECK_THROWS_WITH(evaluate(m, p, o), Catch::Contains("stopped after") && Catch::Contains("max_seconds"));
}

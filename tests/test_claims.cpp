// The claim catalogue: the check's logic on a true and a false synthetic identity, the
// verdicts of proofs/ on the standard cases, and the saved counterexamples re-checked.
#include <catch2/catch.hpp>
#include <filesystem>

#include "apx/claims/claims.hpp"
#include "apx/common/json_input.hpp"
#include "apx/sampling/sampler.hpp"
#include "../proofs/P1.hpp"
#include "../proofs/T2.hpp"
#include "../proofs/estimator.hpp"
#include "../proofs/X.hpp"
#include "../proofs/observable_operators.hpp"
#include "../proofs/path_jets.hpp"
#include "helpers.hpp"

using namespace apx;
using namespace apx::test;

namespace {
const RationalClaim* find_claim(const std::string& id) {
  for (const auto* c : rational_claims())
    if (c->id == id) return c;
  return nullptr;
}
const IntervalClaim* find_interval_claim(const std::string& id) {
  for (const auto* c : interval_claims())
    if (c->id == id) return c;
  return nullptr;
}

// A synthetic identity with logarithms: log(P(o|a)) two ways, the second optionally off by 1e-20.
IntervalClaim synthetic_log(bool wrong) {
  return IntervalClaim{wrong ? "false-log" : "true-log", "synthetic", "log P = log P", "MPFI on both sides",
                       [wrong](const CheckCase& c, const std::function<bool(IntervalComparison&&)>& emit) {
                         const MpfiPrecision precision(kClaimPrecisionBits);
                         for (const Sequence& y : all_sequences(c.model, c.horizon)) {
                           Rational v = open_loop_by_paths(c.model, y);
                           if (v == 0) continue;
                           Mpfi lhs = log(mpfi_of(v)), rhs = log(mpfi_of(Rational(v * 2))) - log(mpfi_of(Rational(2)));
                           if (wrong && y.actions.size() == 2) rhs += mpfi_of(*parse_rational("1e-20"));
                           if (!emit(IntervalComparison{sequence_json(c.model, y), lhs, rhs})) return;
                         }
                       }};
}
std::vector<CheckCase> small_cases() { return standard_cases(std::string(APX_SOURCE_DIR) + "/models", 7, 30, 2); }

// A synthetic identity: P(o|a) against itself, optionally off by 1/1000 on sequences of length 2.
RationalClaim synthetic(bool wrong) {
  return RationalClaim{wrong ? "false" : "true", "synthetic", "P(o|a) = P(o|a)", "paths on both sides", false,
                       [wrong](const CheckCase& c, const std::function<bool(Comparison&&)>& emit) {
                         for (int t = 0; t <= c.horizon; ++t)
                           for (const Sequence& y : all_sequences(c.model, t)) {
                             Rational v = open_loop_by_paths(c.model, y);
                             Rational off = wrong && y.actions.size() == 2 ? Rational(1, 1000) : Rational(0);
                             if (!emit(Comparison{sequence_json(c.model, y), v, v + off})) return;
                           }
                       }};
}
}  // namespace

TEST_CASE("the exact check holds a true identity and refutes a false one with its smallest case", "[claims]") {
  auto cases = small_cases();
  ClaimResult t = check_rational_claim(synthetic(false), cases);
  CHECK(t.verdict == Verdict::Holds);
  CHECK(t.deviation_upper == "0");
  CHECK(t.comparisons > 1000);
  ClaimResult f = check_rational_claim(synthetic(true), cases);
  REQUIRE(f.verdict == Verdict::Refuted);
  CHECK(f.deviation_upper == "1/1000");
  CHECK(f.counterexample.at("horizon").get<int>() == 1);  // shrunk to the first horizon that fails
  CHECK(f.counterexample.at("where").at("actions").size() == 2);
  // the smallest failing case: every strictly smaller case holds
  const std::string failing = f.counterexample.at("case").get<std::string>();
  std::vector<int> size;
  for (const auto& c : cases)
    if (c.label == failing && c.horizon >= 1) size = c.size(), size.back() = 1;
  REQUIRE(!size.empty());
  for (const auto& c : cases)
    if (c.size() < size) CHECK(check_rational_claim(synthetic(true), {c}).verdict == Verdict::Holds);
}

TEST_CASE("the rational identities as printed: verdicts on the standard cases", "[claims]") {
  auto cases = small_cases();
  for (const char* id : {"P2.a", "P2.b", "P3.b", "P3.c", "P4", "P5.a", "P5.b", "T2.b", "T2.e"}) {
    const RationalClaim* c = find_claim(id);
    REQUIRE(c != nullptr);
    ClaimResult r = check_rational_claim(*c, cases);
    INFO(id << ": " << r.evidence);
    CHECK(r.verdict == Verdict::Holds);
    CHECK(r.comparisons > 100);
  }
  for (const char* id : {"P3.a", "P3.d", "P3.e"}) {
    const RationalClaim* c = find_claim(id);
    REQUIRE(c != nullptr);
    ClaimResult r = check_rational_claim(*c, cases);
    INFO(id << ": " << r.evidence);
    CHECK(r.verdict == Verdict::Refuted);
    CHECK(r.counterexample.at("horizon").get<int>() == 0);
  }
}

TEST_CASE("the certified check holds a true identity with logarithms and refutes a false one", "[claims]") {
  auto cases = small_cases();
  ClaimResult t = check_interval_claim(synthetic_log(false), cases);
  CHECK(t.verdict == Verdict::Holds);
  CHECK(t.arithmetic == "interval");
  ClaimResult f = check_interval_claim(synthetic_log(true), cases);
  REQUIRE(f.verdict == Verdict::Refuted);
  CHECK(f.counterexample.at("horizon").get<int>() == 1);
  // a difference of 1e-20 is far above the enclosures' width, so it is found, not lost
  CHECK(*parse_rational(f.deviation_lower) > 0);
}

TEST_CASE("the certified inequality check: equality passes, a certain violation refutes", "[claims]") {
  auto cases = small_cases();
  for (bool wrong : {false, true}) {
    IntervalClaim c = synthetic_log(false);
    c.inequality = true;
    auto inner = c.compare;
    c.compare = [inner, wrong](const CheckCase& k, const std::function<bool(IntervalComparison&&)>& emit) {
      inner(k, [&](IntervalComparison&& cmp) {
        if (wrong) cmp.rhs -= mpfi_of(*parse_rational("1e-20"));  // lhs > rhs by 1e-20
        return emit(std::move(cmp));
      });
    };
    ClaimResult r = check_interval_claim(c, cases);
    CHECK(r.verdict == (wrong ? Verdict::Refuted : Verdict::Holds));
  }
}

TEST_CASE("Theorems 1 and 2 and the gradient expansion as printed: T2.d is refuted, the rest hold", "[claims]") {
  auto cases = small_cases();
  const IntervalClaim* t1 = find_interval_claim("T1");
  const IntervalClaim* t2d = find_interval_claim("T2.d");
  const IntervalClaim* fixed = find_interval_claim("T2.d-corrected");
  REQUIRE(t1);
  REQUIRE(t2d);
  REQUIRE(fixed);
  // the certified claims run on logit policies too (irrational probabilities, interval engine)
  int irrational = 0;
  for (const auto& c : cases) irrational += c.policy.has_rational_probabilities() ? 0 : 1;
  CHECK(irrational >= 5);
  ClaimResult r1 = check_interval_claim(*t1, cases);
  INFO(r1.evidence);
  CHECK(r1.verdict == Verdict::Holds);
  ClaimResult r2 = check_interval_claim(*t2d, cases);
  INFO(r2.evidence);
  CHECK(r2.verdict == Verdict::Refuted);
  ClaimResult r3 = check_interval_claim(*fixed, cases);
  INFO(r3.evidence);
  CHECK(r3.verdict == Verdict::Holds);
  for (const char* id : {"G.1", "G.2", "G.3", "T2.a", "T2.c", "P1.example", "S.1"}) {
    const IntervalClaim* c = find_interval_claim(id);
    REQUIRE(c != nullptr);
    ClaimResult r = check_interval_claim(*c, cases);
    INFO(id << ": " << r.evidence);
    CHECK(r.verdict == Verdict::Holds);
  }
}

TEST_CASE("every saved counterexample still refutes its claim", "[claims]") {
  int checked = 0;
  for (const auto& e : std::filesystem::directory_iterator(std::string(APX_SOURCE_DIR) + "/proofs/counterexamples")) {
    nlohmann::json ce = read_json_file(e.path().string());
    const std::string id = literal_text(ce.at("claim"));
    CheckCase k;
    k.label = e.path().filename().string();
    k.model = model_from_json(ce.at("model"), k.label);
    k.policy = policy_from_json(ce.at("policy"), k.label, k.model);
    k.horizon = std::stoi(literal_text(ce.at("horizon")));
    if (const RationalClaim* c = find_claim(id)) {
      ClaimResult r = check_rational_claim(*c, {k});
      INFO(k.label << ": " << r.evidence);
      CHECK(r.verdict == Verdict::Refuted);
      CHECK(r.counterexample.at("lhs") == literal_text(ce.at("lhs")));
      CHECK(r.counterexample.at("rhs") == literal_text(ce.at("rhs")));
    } else {
      const IntervalClaim* ic = find_interval_claim(id);
      REQUIRE(ic != nullptr);
      ClaimResult r = check_interval_claim(*ic, {k});
      INFO(k.label << ": " << r.evidence);
      CHECK(r.verdict == Verdict::Refuted);
      CHECK(r.counterexample.at("where") == ce.at("where"));
    }
    ++checked;
  }
  CHECK(checked >= 4);
}

TEST_CASE("the sampler: identical for every thread count, close to the exact value", "[claims][threads]") {
  Model m = load_model(model_path("memory2.json"));
  Policy p = load_policy(model_path("memory2-logits.json"), m);
  SamplerOptions o;
  o.horizon = 2;
  o.samples = 3000;
  o.seed = 5;
  SampledEstimate one = sample_estimate(m, p, o);
  o.threads = 2;
  SampledEstimate two = sample_estimate(m, p, o);
  CHECK(one.entropy == two.entropy);
  CHECK(one.gradient == two.gradient);
  EngineOptions eo = options(2, Arithmetic::Interval, Mode::Merged);
  EngineResult ex = evaluate(m, p, eo);
  CHECK(std::abs(one.entropy - ex.entropy.lo) < 5 * one.entropy_se + 1e-12);
}

namespace {
ClaimResult proofs_check_estimator_for_tests(
    const std::string& id, const std::vector<CheckCase>& cases,
    const std::function<std::vector<double>(const CheckCase&, int, std::uint64_t)>& values,
    const std::function<std::vector<double>(const CheckCase&)>& exact) {
  return apx::proofs::check_estimator(id, "synthetic", cases, values, exact);
}
}  // namespace

TEST_CASE("the statistical check refutes a biased estimator", "[claims]") {
  auto cases = small_cases();
  auto unbiased = [](const CheckCase& c, int M, std::uint64_t seed) {
    return std::vector<double>{sample_estimate(c.model, c.policy, apx::proofs::sampler_options(c, M, seed, false)).entropy};
  };
  auto exact = [](const CheckCase& c) {
    EngineOptions o = options(c.horizon, Arithmetic::Exact, Mode::Tree);
    o.log2 = false;
    o.gradient = false;
    EngineResult r = evaluate(c.model, c.policy, o);
    return std::vector<double>{r.entropy.lo};
  };
  ClaimResult good = proofs_check_estimator_for_tests("good", cases, unbiased, exact);
  CHECK(good.verdict == Verdict::Holds);
  ClaimResult bad = proofs_check_estimator_for_tests(
      "biased", cases,
      [&](const CheckCase& c, int M, std::uint64_t seed) {
        auto v = unbiased(c, M, seed);
        v[0] += 0.05;
        return v;
      },
      exact);
  CHECK(bad.verdict == Verdict::Refuted);
}

TEST_CASE("T2: the explicit Lipschitz constants bound the certified norms", "[claims]") {
  const CustomClaim* t2 = nullptr;
  for (const auto* c : custom_claims())
    if (c->id == "T2") t2 = c;
  REQUIRE(t2 != nullptr);
  ClaimResult r = t2->run(small_cases());
  INFO(r.evidence);
  CHECK(r.verdict == Verdict::Holds);
  CHECK(r.comparisons > 10);
}

TEST_CASE("P1: the exact LP certifies that no belief reward exists on the proof's HMM", "[claims]") {
  const CustomClaim* p1 = nullptr;
  for (const auto* c : custom_claims())
    if (c->id == "P1") p1 = c;
  REQUIRE(p1 != nullptr);
  ClaimResult r = p1->run(small_cases());
  INFO(r.evidence);
  CHECK(r.verdict == Verdict::Holds);
  CHECK_THAT(r.evidence, Catch::Contains("prop1.json, T=2) eps* = 0.25"));
  // and where one reading step cannot conflict (T = 0), a reward always exists: R(b) = -H(b)
  CheckCase c0 = small_cases().front();
  c0.horizon = 0;
  ClaimResult r0 = p1->run({c0});
  CHECK(r0.verdict == Verdict::Inconclusive);
}

TEST_CASE("T2's check refutes a bound that is too tight", "[claims]") {
  auto cases = small_cases();
  // a hundredth of the derived constants: the observed norms reach 6.5% and 1.9% of them
  auto tight0 = [](const Mpfi& s, const Mpfi& t) { return Mpfi(proofs::lipschitz_l0(s, t) / 100); };
  auto tight1 = [](const Mpfi& s, const Mpfi& t) { return Mpfi(proofs::lipschitz_l1(s, t) / 100); };
  ClaimResult both = proofs::check_lipschitz(cases, tight0, tight1);
  INFO(both.evidence);
  CHECK(both.verdict == Verdict::Refuted);
  CHECK(both.counterexample.contains("grad_norm"));
  // each bound alone is tested: an over-tight L1 with the true L0 still refutes
  ClaimResult only1 = proofs::check_lipschitz(cases, proofs::lipschitz_l0, tight1);
  CHECK(only1.verdict == Verdict::Refuted);
  ClaimResult fine = proofs::check_lipschitz(cases, proofs::lipschitz_l0, proofs::lipschitz_l1);
  CHECK(fine.verdict == Verdict::Holds);
}

TEST_CASE("P1's LP: a target that a belief reward reproduces gives eps* = 0, -H does not", "[claims]") {
  CheckCase prop1;
  for (const auto& c : small_cases())
    if (c.label == "prop1.json" && c.horizon == 2) prop1 = c;
  REQUIRE(prop1.horizon == 2);
  // sum_i f(b_i) for a nonlinear f is reproduced exactly by R = f
  auto stationary = [](const std::vector<std::vector<Rational>>& beliefs) {
    Rational sum = 0;
    for (const auto& b : beliefs) sum += b[0] * b[0] + Rational(1, 3);
    return mpfi_of(sum);
  };
  proofs::BeliefRewardLp ok = proofs::belief_reward_lp(prop1, stationary);
  CHECK(ok.eps_star == 0);
  CHECK(ok.beliefs > 1);
  // the proof's target: no reward, with the certified least violation 1/4 bit
  proofs::BeliefRewardLp no = proofs::belief_reward_lp(prop1, proofs::negative_entropy_bits);
  CHECK(no.eps_star > Rational(249, 1000));
  CHECK(no.eps_star < Rational(251, 1000));
  // a target that depends on the step, not only the belief: t alone cannot be a belief reward
  // when a belief repeats at different depths (the uniform prior recurs on uninformative steps)
  auto depth = [](const std::vector<std::vector<Rational>>& beliefs) {
    return mpfi_of(Rational(static_cast<long>(beliefs.size() * beliefs.size())));
  };
  CHECK(proofs::belief_reward_lp(prop1, depth).eps_star > 0);
}

TEST_CASE("P4, P5.a, P5.b, T2.b and T2.e hold on the paper's class and refute a process outside it", "[claims]") {
  // Outside the paper's class: the action's probability depends on the hidden state (in state 0
  // the first action's softmax weight doubles), so P_theta(s0, y) no longer factors as mu W F and
  // every one of these identities fails somewhere. The checks differentiate the path sums
  // themselves, so they must notice.
  using namespace apx::proofs;
  auto cases = small_cases();
  const std::vector<std::pair<std::string, decltype(&p4_comparisons)>> checks = {
      {"P4", p4_comparisons}, {"P5.a", p5a_comparisons}, {"P5.b", p5b_comparisons},
      {"T2.b", t2b_comparisons}, {"T2.e", t2e_comparisons}};
  for (const auto& [id, fn] : checks) {
    INFO(id);
    RationalClaim paper{id, "paper's class", "", "", true, [fn = fn](const CheckCase& c, const Emit& emit) {
                          fn(c, paper_factor_maker(c.policy), emit);
                        }};
    RationalClaim hidden{id + " (actions see the hidden state)", "outside the paper's class", "", "", true,
                         [fn = fn](const CheckCase& c, const Emit& emit) {
                           auto pi = std::make_shared<std::vector<std::vector<Rational>>>(c.policy.rational_probabilities());
                           FactorMaker deviant = [pi](const std::vector<int>& params, bool second) -> PolicyFactor {
                             return [pi, params, second](int, int q, int s, int a) {
                               std::vector<Rational> weight((*pi)[q].size(), Rational(1));
                               if (s == 0) weight[0] = 2;
                               return softmax_factor((*pi)[q], weight, q, a, params, second);
                             };
                           };
                           fn(c, deviant, emit);
                         }};
    const ClaimResult holds = check_rational_claim(paper, cases);
    CHECK(holds.verdict == Verdict::Holds);
    CHECK(holds.comparisons > 100);
    CHECK(check_rational_claim(hidden, cases).verdict == Verdict::Refuted);
  }
}

TEST_CASE("path jets: the softmax factor from its definition equals the closed-form derivatives", "[claims]") {
  // pi = (1/2, 1/3, 1/6) in one memory state: d pi_b / d theta_a = pi_b ([a=b] - pi_a) and the
  // second derivatives pi_b ([a=b]-pi_a)([b=c]-pi_c) - pi_b pi_c ([a=c]-pi_a).
  using namespace apx::proofs;
  const std::vector<Rational> pi = {Rational(1, 2), Rational(1, 3), Rational(1, 6)};
  const std::vector<int> params = {0, 1, 2};
  auto delta = [](int a, int b) { return Rational(a == b ? 1 : 0); };
  for (int b = 0; b < 3; ++b) {
    const Jet j = softmax_factor(pi, {1, 1, 1}, 0, b, params, true);
    CHECK(j.v == pi[b]);
    for (int a = 0; a < 3; ++a) {
      CHECK(j.g[a] == pi[b] * (delta(a, b) - pi[a]));
      for (int c = 0; c < 3; ++c)
        CHECK(j.h[a * 3 + c] ==
              pi[b] * (delta(a, b) - pi[a]) * (delta(b, c) - pi[c]) - pi[b] * pi[c] * (delta(a, c) - pi[a]));
    }
  }
}

TEST_CASE("X.1's decision: a synthetic run is refuted against a far claim and holds against its own value", "[claims]") {
  using namespace apx::proofs;
  const Model m = load_model(model_path("two-sensors.json"));
  X1Run run;
  run.memory = 1;
  run.horizon = 2;
  run.samples = 400;
  run.iterations = 60;
  run.step = 1.0;
  run.seed = 5;
  run.final_samples = 20000;
  run.claimed = 1.5;  // near log2(3), far above what the trained policy reaches
  const ClaimResult far = check_x1_run(m, "two-sensors", run);
  REQUIRE(far.verdict == Verdict::Refuted);
  const double reached = far.counterexample.at("final_entropy_estimate").get<double>();
  CHECK(reached < 0.5);
  run.claimed = reached;  // the run's own value: its 99.9% interval lies within +-10%
  CHECK(check_x1_run(m, "two-sensors", run).verdict == Verdict::Holds);
  run.claimed = reached * 1.1;  // the interval straddles the claim's upper edge... or lies inside
  CHECK(check_x1_run(m, "two-sensors", run).verdict != Verdict::Refuted);
}

TEST_CASE("X.3's decision: printed posteriors that no trajectory attains are refuted, attained ones are not", "[claims]") {
  using namespace apx::proofs;
  const Model m = load_model(model_path("memory2.json"));
  const Policy p = load_policy(model_path("memory2-policy.json"), m);
  const int T = 2, S = static_cast<int>(m.initial_support.size());
  REQUIRE(S == 3);
  // every posterior of each type at T, over every sequence the policy can produce
  std::vector<std::vector<double>> attainable(S);
  for (const Sequence& y : all_sequences(m, T)) {
    if (joint_by_paths(m, p, y) == 0) continue;
    Rational z = 0;
    std::vector<Rational> f;
    for (int s0 : m.initial_support) z += m.initial[s0] * open_loop_by_paths(m, y, s0);
    for (int k = 0; k < S; ++k)
      attainable[k].push_back(Rational(m.initial[m.initial_support[k]] * open_loop_by_paths(m, y, m.initial_support[k]) / z)
                                  .convert_to<double>());
  }
  // false: for each type a two-decimal value at least 0.006 from every attainable posterior
  std::vector<double> unattained(S, -1), attained(S);
  for (int k = 0; k < S; ++k) {
    for (int c = 0; c <= 100 && unattained[k] < 0; ++c) {
      double gap = 1;
      for (double v : attainable[k]) gap = std::min(gap, std::abs(v - c / 100.0));
      if (gap > 0.006) unattained[k] = c / 100.0;
    }
    REQUIRE(unattained[k] >= 0);
  }
  const ClaimResult refuted = check_x3_run(m, p, "memory2-policy", T, unattained, 500);
  CHECK(refuted.verdict == Verdict::Refuted);
  // not refuted: each type's printed value is the rounding of a posterior its first sampled
  // trajectory (the check's own seed 31 + k) attains
  Sampler sampler(m, p);
  for (int k = 0; k < S; ++k) {
    SamplerOptions so;
    so.horizon = T;
    so.samples = 1;
    so.seed = 31 + static_cast<std::uint64_t>(k);
    const SampledPath path = sampler.paths(so, k).front();
    Sequence y{path.actions, path.observations};
    Rational z = 0;
    for (int s0 : m.initial_support) z += m.initial[s0] * open_loop_by_paths(m, y, s0);
    const double post = Rational(m.initial[m.initial_support[k]] * open_loop_by_paths(m, y, m.initial_support[k]) / z)
                            .convert_to<double>();
    attained[k] = std::round(post * 100) / 100;
  }
  const ClaimResult open = check_x3_run(m, p, "memory2-policy", T, attained, 500);
  CHECK(open.verdict == Verdict::Inconclusive);
  CHECK(open.evidence.find("expected posterior") != std::string::npos);
}

TEST_CASE("general POMDPs: the claims that carry over get the paper class's verdicts, and T_a matters", "[claims]") {
  auto cases = general_cases(std::string(APX_SOURCE_DIR) + "/models", 7, 16, 2);
  REQUIRE(cases.size() >= 16);
  // every case is outside the paper's class, and on some of them one matrix for every action
  // changes P(o|a): a check that ignored T_a would see a different process
  int sensitive = 0;
  for (const auto& c : cases) {
    REQUIRE(c.model.action_dependent());
    Model first = c.model;
    for (auto& t : first.transition_by_action) t = first.transition_by_action[0];
    for (const Sequence& y : all_sequences(c.model, std::min(c.horizon, 1)))
      if (open_loop_by_paths(c.model, y) != open_loop_by_paths(first, y)) {
        ++sensitive;
        break;
      }
  }
  CHECK(sensitive >= 4);
  // the scope each claim declares: the experiment's and the proof's own HMM stay in the paper's class
  for (const auto* c : interval_claims())
    CHECK((c->scope == ClaimScope::PaperClass) == (c->id == "P1.example"));
  for (const auto* c : custom_claims())
    CHECK((c->scope == ClaimScope::PaperClass) == (c->id == "X.1" || c->id == "X.3"));
  for (const auto* c : rational_claims()) CHECK(c->scope == ClaimScope::AlsoGeneral);
  for (const char* id : {"P2.a", "P2.b", "P3.b", "P3.c", "P4", "P5.a", "P5.b", "T2.b", "T2.e"}) {
    ClaimResult r = check_rational_claim(*find_claim(id), cases);
    INFO(id << ": " << r.evidence);
    CHECK(r.verdict == Verdict::Holds);
    CHECK(r.comparisons > 100);
  }
  for (const char* id : {"P3.a", "P3.d", "P3.e"})
    CHECK(check_rational_claim(*find_claim(id), cases).verdict == Verdict::Refuted);
  for (const char* id : {"T1", "G.1", "T2.d-corrected", "T2.c"}) {
    ClaimResult r = check_interval_claim(*find_interval_claim(id), cases);
    INFO(id << ": " << r.evidence);
    CHECK(r.verdict == Verdict::Holds);
  }
  CHECK(check_interval_claim(*find_interval_claim("T2.d"), cases).verdict == Verdict::Refuted);
  // P2.a's operators built from the first action's matrix alone: a false identity on this class
  RationalClaim one_matrix = *find_claim("P2.a");
  one_matrix.compare = [](const CheckCase& c, const std::function<bool(Comparison&&)>& emit) {
    Model first = c.model;
    for (auto& t : first.transition_by_action) t = first.transition_by_action[0];
    for (int t = 0; t <= c.horizon; ++t)
      for (const Sequence& y : all_sequences(c.model, t))
        if (!emit(Comparison{sequence_json(c.model, y), open_loop_by_paths(c.model, y),
                             proofs::operator_product(first, y, proofs::initial_vector(first))}))
          return;
  };
  ClaimResult wrong = check_rational_claim(one_matrix, cases);
  CHECK(wrong.verdict == Verdict::Refuted);
  CHECK(wrong.counterexample.at("horizon").get<int>() == 1);
}

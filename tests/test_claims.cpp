// The claim catalogue: the check's logic on a true and a false synthetic identity, the
// verdicts of proofs/ on the standard cases, and the saved counterexamples re-checked.
#include <catch2/catch.hpp>
#include <filesystem>

#include "apx/claims.hpp"
#include "apx/json_input.hpp"
#include "helpers.hpp"

using namespace apx;
using namespace apx::test;

namespace {
const RationalClaim* find_claim(const std::string& id) {
  for (const auto* c : rational_claims())
    if (c->id == id) return c;
  return nullptr;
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

TEST_CASE("every saved counterexample still refutes its claim", "[claims]") {
  int checked = 0;
  for (const auto& e : std::filesystem::directory_iterator(std::string(APX_SOURCE_DIR) + "/proofs/counterexamples")) {
    nlohmann::json ce = read_json_file(e.path().string());
    const RationalClaim* c = find_claim(literal_text(ce.at("claim")));
    REQUIRE(c != nullptr);
    CheckCase k;
    k.label = e.path().filename().string();
    k.model = model_from_json(ce.at("model"), k.label);
    k.policy = policy_from_json(ce.at("policy"), k.label, k.model);
    k.horizon = std::stoi(literal_text(ce.at("horizon")));
    ClaimResult r = check_rational_claim(*c, {k});
    INFO(k.label << ": " << r.evidence);
    CHECK(r.verdict == Verdict::Refuted);
    CHECK(r.counterexample.at("lhs") == literal_text(ce.at("lhs")));
    CHECK(r.counterexample.at("rhs") == literal_text(ce.at("rhs")));
    ++checked;
  }
  CHECK(checked >= 3);
}

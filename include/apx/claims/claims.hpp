// The claim catalogue's machinery: cases, verdicts, and the exact check of an identity between
// rational quantities. The claims themselves live in proofs/, one file per claim id.
#pragma once
#include <cstdint>
#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "apx/model/model.hpp"
#include "apx/numbers/log.hpp"
#include "apx/model/policy.hpp"

namespace apx {

enum class Verdict { Holds, Refuted, Inconclusive };
const char* verdict_name(Verdict v);

// The models a claim is checked on. The paper states every claim for its class, one transition
// matrix P(s'|s). AlsoGeneral: the statement reads unchanged when P(s'|s, a) depends on the
// action (T read as the action's T_a where it appears), so apx verify checks it on the paper's
// class and again, separately, on general POMDPs (general_cases); a claim that holds on the first
// and is refuted on the second is a finding about the general class.
enum class ClaimScope { PaperClass, AlsoGeneral };
// "paper" or "general": the class of the cases a ClaimResult was checked on.
const char* class_name(bool general);

// One model, policy and horizon that a claim is checked on.
// The MPFI precision of the catalogue's certified sides: every interval and custom claim runs
// under MpfiPrecision(kClaimPrecisionBits) (check_interval_claim; custom claims as registered).
constexpr int kClaimPrecisionBits = 128;

struct CheckCase {
  std::string label;
  Model model;
  Policy policy;
  int horizon = 0;
  // Size for "smallest counterexample": states, observations, actions, memory, horizon.
  std::vector<int> size() const;
};

// One comparison of the two sides of an identity, at a place (a sequence y, an s0, ...).
struct Comparison {
  nlohmann::json where;
  Rational lhs, rhs;
};

// An identity between rational quantities, checked exactly: "equal" means equal.
struct RationalClaim {
  std::string id;         // as in ../shared/paper/claims.md
  std::string statement;  // one line
  std::string equation;   // the equation as printed
  std::string method;     // how each side is computed, independently of the identity
  bool needs_policy = true;
  // Calls emit for every comparison on the case; emit returns false to stop early.
  std::function<void(const CheckCase&, const std::function<bool(Comparison&&)>& emit)> compare;
  ClaimScope scope = ClaimScope::PaperClass;  // set by the registration
};

// An identity involving logarithms, checked with certified enclosures (MPFI): HOLDS when every
// enclosure of lhs - rhs contains 0 and is narrower than kHoldsWidth; REFUTED as soon as one
// excludes 0; INCONCLUSIVE otherwise.
struct IntervalComparison {
  nlohmann::json where;
  Mpfi lhs, rhs;
};
constexpr double kHoldsWidth = 1e-30;
struct IntervalClaim {
  std::string id, statement, equation, method;
  std::function<void(const CheckCase&, const std::function<bool(IntervalComparison&&)>& emit)> compare;
  // An inequality lhs <= rhs instead of an identity: REFUTED when lhs > rhs is certain; an
  // enclosure of lhs - rhs that straddles 0 counts as equality (HOLDS when narrower than
  // kHoldsWidth, INCONCLUSIVE otherwise).
  bool inequality = false;
  ClaimScope scope = ClaimScope::PaperClass;  // set by the registration
};
std::vector<const IntervalClaim*>& interval_claims();
struct RegisterIntervalClaim {
  explicit RegisterIntervalClaim(const IntervalClaim& c, ClaimScope scope = ClaimScope::PaperClass);
};

struct ClaimResult;
// A claim with its own procedure (the statistical claims about the sampled estimator).
struct CustomClaim {
  std::string id, statement;
  std::function<ClaimResult(const std::vector<CheckCase>& cases)> run;
  ClaimScope scope = ClaimScope::PaperClass;  // set by the registration
};
std::vector<const CustomClaim*>& custom_claims();
// The folder of the embedded models (set by apx verify): the experiment's claims read the grid
// world from it.
std::string& claims_models_dir();
struct RegisterCustomClaim {
  explicit RegisterCustomClaim(const CustomClaim& c, ClaimScope scope = ClaimScope::PaperClass);
};

struct ClaimResult {
  std::string id, statement;
  Verdict verdict = Verdict::Inconclusive;
  int cases = 0;
  std::uint64_t comparisons = 0;
  std::string deviation_lower = "0", deviation_upper = "0";  // largest |lhs - rhs| found (enclosed)
  bool general = false;               // checked on general POMDPs (general_cases), not the paper's class
  std::string arithmetic = "exact";  // "exact", "interval" (certified), or "sampled" (double, statistical)
  nlohmann::json counterexample;                             // null unless refuted
  std::string evidence;                                      // one line
};

// Checks on every case, smallest first. The first case with a difference refutes the claim;
// its horizon is then shrunk while the claim still fails, and the smallest sequence y is kept.
ClaimResult check_rational_claim(const RationalClaim& claim, std::vector<CheckCase> cases);

ClaimResult check_interval_claim(const IntervalClaim& claim, std::vector<CheckCase> cases);

// The catalogue: every claim registered by a file in proofs/.
std::vector<const RationalClaim*>& rational_claims();
struct RegisterRationalClaim {
  explicit RegisterRationalClaim(const RationalClaim& c, ClaimScope scope = ClaimScope::PaperClass);
};

// The cases of the catalogue: the embedded models with their policies, and a seeded random
// family of varying N, |O|, |A|, K and T with zero entries: rational-probability policies (with
// zeros) and, for about half the cases (chosen by a hash of the seed), rational logits in
// [-2, 2] (irrational softmax probabilities).
std::vector<CheckCase> standard_cases(const std::string& models_dir, std::uint64_t seed, int random_cases,
                                      int max_horizon);
// The cases of the general class: the embedded general POMDPs (models whose transitions depend on
// the action) at horizons 0..2, and a seeded random family of general POMDPs (2 or 3 actions,
// each with its own transition matrix; a draw whose matrices come out equal is skipped), with
// policies drawn as in standard_cases.
std::vector<CheckCase> general_cases(const std::string& models_dir, std::uint64_t seed, int random_cases,
                                     int max_horizon);

// The whole catalogue as apx verify runs it: every claim on the paper's class, and the claims
// that carry over again on general POMDPs; X.2 (a timing on the paper's machine) as
// INCONCLUSIVE with its reason. Throws InputError for an unknown id or models folder.
struct CatalogueOptions {
  std::string models_dir = "models";
  std::uint64_t seed = 1;
  int cases = 60, general_cases = 30, max_horizon = 3;
  bool paper = true, general = true;  // which classes
  std::vector<std::string> ids;       // empty: all
  std::function<void(const std::string& id, bool general)> on_claim;  // before each check
};
struct CatalogueEntry {
  ClaimResult result;
  std::string equation;  // as printed (the statement for custom claims)
};
std::vector<std::string> claim_ids();
std::vector<CatalogueEntry> run_catalogue(const CatalogueOptions& options);

// ---- independent reference quantities, by summing over state paths (no observable operators) ----
struct Sequence {
  std::vector<int> actions, observations;  // a_{0:t}, o_{0:t}
};
// Every (a_{0:t}, o_{0:t}) with t = horizon, actions first varying slowest; shortest first when
// used for several horizons.
std::vector<Sequence> all_sequences(const Model& m, int horizon);
// P(o_{0:t} | a_{0:t}) open loop, or with s0 >= 0 from that initial state: the sum over state
// paths s_{0:t} of mu0(s0) prod_i E(o_i | s_i, a_i) prod_{i<t} P(s_{i+1} | s_i).
Rational open_loop_by_paths(const Model& m, const Sequence& y, int s0 = -1);
// pi(a_i | o_{0:i-1}) for i = 0..t under a rational-probability policy.
std::vector<Rational> policy_factors(const Policy& p, const Sequence& y);
// P_theta(y) (s0 < 0) or P_theta(y | s0): the sum over state paths of the whole process.
Rational joint_by_paths(const Model& m, const Policy& p, const Sequence& y, int s0 = -1);
// The prefix y_{0:i}.
Sequence prefix(const Sequence& y, std::size_t length);
nlohmann::json sequence_json(const Model& m, const Sequence& y);

}  // namespace apx

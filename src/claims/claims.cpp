#include "apx/claims/claims.hpp"
#include "apx/common/hash.hpp"

#include <algorithm>
#include <deque>
#include <cstdio>
#include <filesystem>

#include "apx/common/error.hpp"
#include "apx/claims/random_model.hpp"

namespace apx {

const char* verdict_name(Verdict v) {
  switch (v) {
    case Verdict::Holds: return "HOLDS";
    case Verdict::Refuted: return "REFUTED";
    case Verdict::Inconclusive: return "INCONCLUSIVE";
  }
  return "?";
}

const char* class_name(bool general) { return general ? "general" : "paper"; }

std::vector<int> CheckCase::size() const {
  return {model.n_states(), model.n_obs(), model.n_actions(), policy.memory, horizon};
}


namespace {
// The registries keep the claims in the order of their files in proofs/ (file "ID.cpp"), not in
// the order the linker happens to run the registrations: verify's output must not depend on
// how the objects are grouped into libraries.
template <class C>
void insert_in_file_order(std::vector<const C*>& all, const C* c);

// Owns every registered claim (a deque: stable addresses) and frees them at exit, so that a leak
// checker sees no claim left behind.
template <class C>
C* kept(const C& c) {
  static std::deque<C> store;
  store.push_back(c);
  return &store.back();
}

template <class C>
void insert_in_file_order(std::vector<const C*>& all, const C* c) {
  auto file = [](const C* x) { return x->id + ".cpp"; };
  all.insert(std::upper_bound(all.begin(), all.end(), c, [&](const C* a, const C* b) { return file(a) < file(b); }), c);
}
}  // namespace

std::vector<const RationalClaim*>& rational_claims() {
  static std::vector<const RationalClaim*> all;
  return all;
}
RegisterRationalClaim::RegisterRationalClaim(const RationalClaim& c, ClaimScope scope) {
  auto* held = kept(c);
  held->scope = scope;
  insert_in_file_order(rational_claims(), held);
}

namespace {
// Shrinks a failing case's horizon while `run` still finds a failure (`failed(outcome)`); leaves
// the smallest failing case in `c` and its outcome in `o`.
template <class Outcome, class Run, class Failed>
void shrink_horizon(CheckCase& c, Outcome& o, Run run, Failed failed) {
  const CheckCase original = c;
  for (int t = original.horizon - 1; t >= 0; --t) {
    CheckCase shorter = original;
    shorter.horizon = t;
    Outcome s = run(shorter);
    if (!failed(s)) break;
    c = shorter;
    o = std::move(s);
  }
}

// The re-runnable counterexample: the case, the place, and both sides.
nlohmann::json counterexample_json(const CheckCase& c, const nlohmann::json& where, nlohmann::json lhs, nlohmann::json rhs) {
  return {{"case", c.label},
          {"horizon", c.horizon},
          {"model", model_to_json(c.model)},
          {"policy", policy_to_json(c.policy, c.model)},
          {"where", where},
          {"lhs", std::move(lhs)},
          {"rhs", std::move(rhs)}};
}
}  // namespace

namespace {
// The first difference on a case, or nothing; counts the comparisons and the largest |lhs - rhs|.
struct CaseOutcome {
  bool differs = false;
  Comparison first;
  std::uint64_t comparisons = 0;
  Rational largest = 0;
};
CaseOutcome run_case(const RationalClaim& claim, const CheckCase& c) {
  CaseOutcome out;
  claim.compare(c, [&](Comparison&& cmp) {
    ++out.comparisons;
    Rational d = abs(Rational(cmp.lhs - cmp.rhs));
    if (d > out.largest) out.largest = d;
    if (d != 0) {
      out.differs = true;
      out.first = std::move(cmp);
      return false;  // the first difference, in the order of the sequences, is the smallest
    }
    return true;
  });
  return out;
}
}  // namespace

ClaimResult check_rational_claim(const RationalClaim& claim, std::vector<CheckCase> cases) {
  std::stable_sort(cases.begin(), cases.end(), [](const CheckCase& a, const CheckCase& b) { return a.size() < b.size(); });
  ClaimResult r;
  r.id = claim.id;
  r.statement = claim.statement;
  Rational largest = 0;
  int irrational = 0;  // cases whose softmax probabilities are irrational: not an exact question
  for (const CheckCase& c : cases) {
    if (claim.needs_policy && !c.policy.has_rational_probabilities()) {
      ++irrational;
      continue;
    }
    CaseOutcome o = run_case(claim, c);
    ++r.cases;
    r.comparisons += o.comparisons;
    if (o.largest > largest) largest = o.largest;
    if (!o.differs) continue;
    CheckCase smallest = c;
    shrink_horizon(
        smallest, o, [&](const CheckCase& k) { return run_case(claim, k); }, [](const CaseOutcome& x) { return x.differs; });
    r.verdict = Verdict::Refuted;
    r.deviation_lower = r.deviation_upper = abs(Rational(o.first.lhs - o.first.rhs)).str();
    r.counterexample = counterexample_json(smallest, o.first.where, o.first.lhs.str(), o.first.rhs.str());
    r.evidence = "differs on " + smallest.label + " at horizon " + std::to_string(smallest.horizon) + ": lhs " +
                 to_display(o.first.lhs) + ", rhs " + to_display(o.first.rhs) + " (exact)";
    return r;
  }
  if (r.comparisons == 0) {
    r.evidence = "no case applies: nothing was compared";
    return r;  // INCONCLUSIVE
  }
  r.verdict = Verdict::Holds;
  r.deviation_lower = r.deviation_upper = largest.str();
  r.evidence = "exactly equal on " + std::to_string(r.comparisons) + " comparisons over " + std::to_string(r.cases) +
               " cases";
  if (irrational > 0)
    r.evidence += " (" + std::to_string(irrational) + " logit-policy cases skipped: their probabilities are irrational)";
  return r;
}

std::string& claims_models_dir() {
  static std::string dir = "models";
  return dir;
}

std::vector<const CustomClaim*>& custom_claims() {
  static std::vector<const CustomClaim*> all;
  return all;
}
RegisterCustomClaim::RegisterCustomClaim(const CustomClaim& c, ClaimScope scope) {
  auto* held = kept(c);
  held->scope = scope;
  held->run = [run = c.run](const std::vector<CheckCase>& cases) {
    const MpfiPrecision precision(kClaimPrecisionBits);
    return run(cases);
  };
  insert_in_file_order(custom_claims(), held);
}

std::vector<const IntervalClaim*>& interval_claims() {
  static std::vector<const IntervalClaim*> all;
  return all;
}
RegisterIntervalClaim::RegisterIntervalClaim(const IntervalClaim& c, ClaimScope scope) {
  auto* held = kept(c);
  held->scope = scope;
  insert_in_file_order(interval_claims(), held);
}

namespace {
struct IntervalOutcome {
  bool excludes_zero = false, too_wide = false;
  IntervalComparison first;       // the first difference excluding 0
  std::uint64_t comparisons = 0, ties = 0;  // ties: inequality cases where lhs - rhs straddles 0
  Mpfi largest{0};                // enclosure of the largest |lhs - rhs| (by upper bound)
  double widest = 0;
};
IntervalOutcome run_interval_case(const IntervalClaim& claim, const CheckCase& c) {
  IntervalOutcome out;
  claim.compare(c, [&](IntervalComparison&& cmp) {
    ++out.comparisons;
    Mpfi diff = cmp.lhs - cmp.rhs;
    if (claim.inequality) {
      Enclosure e = enclosure_of(diff);
      if (e.hi <= 0) return true;  // lhs <= rhs, certainly
    }
    Mpfi d = abs(diff);
    Enclosure e = enclosure_of(d);
    if (e.hi > enclosure_of(out.largest).hi) out.largest = d;
    out.widest = std::max(out.widest, e.width());
    if (e.width() >= kHoldsWidth || !(e.hi < 1e300)) out.too_wide = true;
    const bool violated = claim.inequality ? mpfr_sgn(&diff.backend().data()->left) > 0
                                           : mpfr_sgn(&d.backend().data()->left) > 0;  // |lhs - rhs| > 0 certainly
    if (claim.inequality && !violated) ++out.ties;
    if (violated) {
      out.excludes_zero = true;
      out.first = std::move(cmp);
      return false;
    }
    return true;
  });
  return out;
}
}  // namespace

ClaimResult check_interval_claim(const IntervalClaim& claim, std::vector<CheckCase> cases) {
  const MpfiPrecision precision(kClaimPrecisionBits);
  std::stable_sort(cases.begin(), cases.end(), [](const CheckCase& a, const CheckCase& b) { return a.size() < b.size(); });
  ClaimResult r;
  r.id = claim.id;
  r.statement = claim.statement;
  r.arithmetic = "interval";
  Mpfi largest = 0;
  bool too_wide = false;
  double widest = 0;
  std::uint64_t ties = 0;
  int irrational = 0;
  for (const CheckCase& c : cases) {
    IntervalOutcome o = run_interval_case(claim, c);
    ++r.cases;
    if (!c.policy.has_rational_probabilities()) ++irrational;
    r.comparisons += o.comparisons;
    too_wide = too_wide || o.too_wide;
    widest = std::max(widest, o.widest);
    ties += o.ties;
    if (enclosure_of(o.largest).hi > enclosure_of(largest).hi) largest = o.largest;
    if (!o.excludes_zero) continue;
    CheckCase smallest = c;
    shrink_horizon(
        smallest, o, [&](const CheckCase& k) { return run_interval_case(claim, k); },
        [](const IntervalOutcome& x) { return x.excludes_zero; });
    Enclosure lhs = enclosure_of(o.first.lhs), rhs = enclosure_of(o.first.rhs);
    Enclosure dev = enclosure_of(Mpfi(abs(Mpfi(o.first.lhs - o.first.rhs))));
    r.verdict = Verdict::Refuted;
    r.deviation_lower = dev.lower;
    r.deviation_upper = dev.upper;
    r.counterexample = counterexample_json(smallest, o.first.where, {{"lower", lhs.lower}, {"upper", lhs.upper}},
                                           {{"lower", rhs.lower}, {"upper", rhs.upper}});
    char buf[200];
    std::snprintf(buf, sizeof buf, ": lhs in [%.6g, %.6g], rhs in [%.6g, %.6g] (certified, outward to 6 digits)", lhs.lo,
                  lhs.hi, rhs.lo, rhs.hi);
    r.evidence = "differs on " + smallest.label + " at horizon " + std::to_string(smallest.horizon) + buf;
    return r;
  }
  Enclosure dev = enclosure_of(largest);
  r.deviation_lower = dev.lower;
  r.deviation_upper = dev.upper;
  char w[32];
  std::snprintf(w, sizeof w, "%.2g", widest);
  if (r.comparisons == 0) {
    r.evidence = "no case applies: nothing was compared";
  } else if (too_wide) {
    r.verdict = Verdict::Inconclusive;
    r.evidence = "every enclosure contains 0, but the widest is " + std::string(w) + " (>= 1e-30): raise the precision";
  } else {
    r.verdict = Verdict::Holds;
    char bound[32];
    std::snprintf(bound, sizeof bound, "%.2g", dev.hi + 0.0);
    if (claim.inequality)
      r.evidence = "lhs <= rhs (certified) on " + std::to_string(r.comparisons) + " comparisons over " +
                   std::to_string(r.cases) + " cases (" + std::to_string(irrational) + " with logit policies); " +
                   std::to_string(ties) + " are equalities within " + w;
    else
      r.evidence = "|lhs - rhs| <= " + std::string(bound) + " (certified) on " + std::to_string(r.comparisons) +
                   " comparisons over " + std::to_string(r.cases) + " cases (" + std::to_string(irrational) +
                   " with logit policies), widest enclosure " + w;
  }
  return r;
}

namespace {
// The embedded models with a -policy.json beside them, of one class, at horizons 0..min(T, 2).
void embedded_cases(const std::string& models_dir, bool general, int max_horizon, std::vector<CheckCase>& out) {
  namespace fs = std::filesystem;
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(models_dir)) {
    std::string f = e.path().filename().string();
    if (f.size() > 5 && f.substr(f.size() - 5) == ".json" && fs::exists(models_dir + "/" + f.substr(0, f.size() - 5) + "-policy.json"))
      names.push_back(f.substr(0, f.size() - 5));
  }
  std::sort(names.begin(), names.end());
  for (const auto& n : names) {
    Model m = load_model(models_dir + "/" + n + ".json");
    if (m.action_dependent() != general) continue;
    Policy p = load_policy(models_dir + "/" + n + "-policy.json", m);
    for (int t = 0; t <= std::min(max_horizon, 2); ++t) out.push_back(CheckCase{n + ".json", m, p, t});
  }
}

CheckCase random_case(std::uint64_t s, const RandomModelSpec& spec, const Model& m, int memory, int horizon) {
  // About half the cases get logit policies: the top bit of a hash of the seed, so that the
  // choice is independent of the sizes and horizons (which cycle with the case's index).
  const bool logits = hash::seed_coin(s);
  Policy p = random_policy(s, m, memory, logits);
  return CheckCase{"random seed " + std::to_string(s) + " (" + std::to_string(spec.states) + " states, " +
                       std::to_string(spec.observations) + " observations, " + std::to_string(spec.actions) +
                       " actions" + (spec.action_dependent ? " with their own transitions" : "") +
                       ", K=" + std::to_string(p.memory) + (logits ? ", logits" : "") + ")",
                   m, p, horizon};
}
}  // namespace

std::vector<CheckCase> standard_cases(const std::string& models_dir, std::uint64_t seed, int random_cases,
                                      int max_horizon) {
  std::vector<CheckCase> out;
  embedded_cases(models_dir, false, max_horizon, out);
  for (int i = 0; i < random_cases; ++i) {
    const std::uint64_t s = hash::seed_step(seed, static_cast<std::uint64_t>(i));
    RandomModelSpec spec{1 + i % 3, 1 + (i / 3) % 3, 1 + (i / 9) % 3, 0.3, 6};
    out.push_back(random_case(s, spec, random_model(s, spec), i % 3, i % (max_horizon + 1)));
  }
  return out;
}

std::vector<CheckCase> general_cases(const std::string& models_dir, std::uint64_t seed, int random_cases,
                                     int max_horizon) {
  std::vector<CheckCase> out;
  embedded_cases(models_dir, true, max_horizon, out);
  // a separate stream of seeds from standard_cases' (the same seed would repeat its first matrix)
  const std::uint64_t stream = hash::seed_step(seed, 0x9e3779b97f4a7c15ULL);
  for (int i = 0, drawn = 0; drawn < random_cases && i < 20 * random_cases + 20; ++i) {
    const std::uint64_t s = hash::seed_step(stream, static_cast<std::uint64_t>(i));
    RandomModelSpec spec{2 + drawn % 2, 1 + (drawn / 2) % 3, 2 + (drawn / 6) % 2, 0.3, 6};  // one state would be one matrix
    spec.action_dependent = true;
    Model m = random_model(s, spec);
    if (!m.action_dependent()) continue;  // the draws agreed: a paper-class model
    out.push_back(random_case(s, spec, m, drawn % 3, drawn % (max_horizon + 1)));
    ++drawn;
  }
  return out;
}

std::vector<std::string> claim_ids() {
  std::vector<std::string> ids;
  for (const auto* c : rational_claims()) ids.push_back(c->id);
  for (const auto* c : interval_claims()) ids.push_back(c->id);
  for (const auto* c : custom_claims()) ids.push_back(c->id);
  ids.push_back("X.2");
  return ids;
}

std::vector<CatalogueEntry> run_catalogue(const CatalogueOptions& o) {
  if (!std::filesystem::is_directory(o.models_dir))
    throw InputError(o.models_dir, "", "is not a folder of models", "run from the repository root or pass {models}");
  const auto ids = claim_ids();
  for (const auto& id : o.ids)
    if (std::find(ids.begin(), ids.end(), id) == ids.end()) {
      std::string all;
      for (const auto& x : ids) all += (all.empty() ? "" : ", ") + x;
      throw InputError("", "{claims}", "unknown claim id \"" + id + "\"", "the ids are " + all);
    }
  std::vector<CheckCase> cases, general;
  if (o.paper) cases = standard_cases(o.models_dir, o.seed, o.cases, o.max_horizon);
  if (o.general) general = general_cases(o.models_dir, o.seed, o.general_cases, o.max_horizon);
  claims_models_dir() = o.models_dir;
  struct Entry {
    std::string id, equation;
    ClaimScope scope;
    std::function<ClaimResult(const std::vector<CheckCase>&)> run;
  };
  std::vector<Entry> entries;
  for (const auto* c : rational_claims())
    entries.push_back({c->id, c->equation, c->scope, [c](const auto& k) { return check_rational_claim(*c, k); }});
  for (const auto* c : interval_claims())
    entries.push_back({c->id, c->equation, c->scope, [c](const auto& k) { return check_interval_claim(*c, k); }});
  for (const auto* c : custom_claims())
    entries.push_back({c->id, c->statement, c->scope, [c](const auto& k) { return c->run(k); }});
  // Every id of claims.md appears; these have no check in proofs/, and say why.
  const std::vector<std::pair<std::string, std::string>> pending = {
      {"X.2", "a timing on the paper's machine (Intel i7-12700), which cannot be checked here; apx's own run takes "
              "1.05-1.54 ms per iteration on this machine's one core, depending on its load (apx bench --train "
              "models/gridworld.json)"}};
  for (const auto& [id, why] : pending)
    entries.push_back({id, "", ClaimScope::PaperClass, [id = id, why = why](const auto&) {
                         ClaimResult r;
                         r.id = id;
                         r.statement = "(see ../shared/paper/claims.md)";
                         r.arithmetic = "none";
                         r.evidence = why;
                         return r;  // INCONCLUSIVE: nothing was checked
                       }});
  std::vector<CatalogueEntry> out;
  for (const auto& entry : entries) {
    if (!o.ids.empty() && std::find(o.ids.begin(), o.ids.end(), entry.id) == o.ids.end()) continue;
    for (bool on_general : {false, true}) {
      if (on_general ? !(o.general && entry.scope == ClaimScope::AlsoGeneral) : !o.paper) continue;
      if (o.on_claim) o.on_claim(entry.id, on_general);
      CatalogueEntry e{entry.run(on_general ? general : cases), entry.equation};
      e.result.general = on_general;
      out.push_back(std::move(e));
    }
  }
  return out;
}

std::vector<Sequence> all_sequences(const Model& m, int horizon) {
  std::vector<Sequence> out{Sequence{}};
  for (int t = 0; t <= horizon; ++t) {
    std::vector<Sequence> next;
    for (const auto& y : out)
      for (int a = 0; a < m.n_actions(); ++a)
        for (int o = 0; o < m.n_obs(); ++o) {
          Sequence z = y;
          z.actions.push_back(a);
          z.observations.push_back(o);
          next.push_back(std::move(z));
        }
    out.swap(next);
  }
  return out;
}

namespace {
// Sum over s_{i..t} given s_i = s of prod_j [f_j E(o_j | s_j, a_j)] prod_j P(s_{j+1} | s_j, a_j), where
// f_j is the policy's factor pi(a_j | o_{0:j-1}) (or 1 open loop): the process step by step.
Rational paths_from(const Model& m, const Sequence& y, const std::vector<Rational>* f, std::size_t i, int s) {
  Rational e = m.emission[s][y.actions[i]][y.observations[i]];
  if (f) e *= (*f)[i];
  if (e == 0 || i + 1 == y.actions.size()) return e;
  Rational sum = 0;
  for (int n = 0; n < m.n_states(); ++n)
    if (m.transition_of(y.actions[i])[s][n] != 0) sum += m.transition_of(y.actions[i])[s][n] * paths_from(m, y, f, i + 1, n);
  return e * sum;
}
Rational paths(const Model& m, const Sequence& y, const std::vector<Rational>* f, int s0) {
  if (s0 >= 0) return paths_from(m, y, f, 0, s0);
  Rational sum = 0;
  for (int s = 0; s < m.n_states(); ++s)
    if (m.initial[s] != 0) sum += m.initial[s] * paths_from(m, y, f, 0, s);
  return sum;
}
}  // namespace

Rational open_loop_by_paths(const Model& m, const Sequence& y, int s0) { return paths(m, y, nullptr, s0); }

std::vector<Rational> policy_factors(const Policy& p, const Sequence& y) {
  auto pi = p.rational_probabilities();
  std::vector<Rational> f;
  int q = 0;
  for (std::size_t i = 0; i < y.actions.size(); ++i) {
    f.push_back(pi[q][y.actions[i]]);
    q = p.next[q][y.observations[i]];
  }
  return f;
}

Rational joint_by_paths(const Model& m, const Policy& p, const Sequence& y, int s0) {
  std::vector<Rational> f = policy_factors(p, y);
  return paths(m, y, &f, s0);
}

Sequence prefix(const Sequence& y, std::size_t length) {
  Sequence z;
  z.actions.assign(y.actions.begin(), y.actions.begin() + static_cast<long>(length));
  z.observations.assign(y.observations.begin(), y.observations.begin() + static_cast<long>(length));
  return z;
}

nlohmann::json sequence_json(const Model& m, const Sequence& y) {
  nlohmann::json a = nlohmann::json::array(), o = nlohmann::json::array();
  for (int x : y.actions) a.push_back(m.actions[x]);
  for (int x : y.observations) o.push_back(m.observations[x]);
  return {{"actions", a}, {"observations", o}};
}

}  // namespace apx

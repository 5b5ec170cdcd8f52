// P1 (Proposition 1): there is no belief-based reward R : Delta(S) -> R with
//   sum_{i=0}^{t} R(b_i) = -H(S0 | y_{0:t})   for every reachable y_{0:t},
// where b_i = P(S0 | y_{0:i}). For a model, policy and horizon this is a linear feasibility
// problem in the values R(b) over the distinct reachable beliefs (exact rational posteriors, so
// "distinct" is decidable). apx solves, with CGAL's exact LP solver (Gmpq),
//   minimise eps >= 0  subject to  -eps - hi_t <= sum_{i<=t} R(b_i) <= eps - lo_t
// for every reachable prefix, where [lo_t, hi_t] is a rational enclosure (MPFI endpoints, exact)
// of -H(S0|y_{0:t}) in bits. The relaxed constraints contain the true ones, so the optimum
// eps* of this LP is at most the true one: eps* > 0 certifies that no such R exists.
// The claim is that such an R does not exist in general; one certified case proves it. The
// evidence lists on how many cases no R exists, and the proof's HMM (prop1.json) at T = 2.
// Scope: also checked on general POMDPs (P(s'|s, a)): the statement does not name the transition matrix.
#include <CGAL/Gmpq.h>
#include <CGAL/QP_functions.h>
#include <CGAL/QP_models.h>

#include <map>
#include <sstream>

#include "P1.hpp"

namespace apx::proofs {
namespace {
CGAL::Gmpq gmpq_of(const Rational& q) { return CGAL::Gmpq(q.str()); }

Rational rational_of(const mpfr_t x) {
  Rational q;
  mpfr_get_q(q.backend().data(), x);
  return q;
}
Rational rational_of(const CGAL::Gmpq& g) {
  Rational q;
  mpq_set(q.backend().data(), g.mpq());
  return q;
}

}  // namespace

BeliefRewardLp belief_reward_lp(const CheckCase& c, const BeliefTarget& target) {
  const MpfiPrecision precision(kClaimPrecisionBits);
  std::map<std::vector<Rational>, int> belief_index;
  // each constraint: the beliefs along the prefix, and the target enclosed
  std::vector<std::pair<std::vector<int>, Mpfi>> rows;
  for (int t = 0; t <= c.horizon; ++t)
    for (const Sequence& y : all_sequences(c.model, t)) {
      if (joint_by_paths(c.model, c.policy, y) == 0) continue;
      std::vector<int> path;
      std::vector<std::vector<Rational>> beliefs;
      for (std::size_t i = 1; i <= y.actions.size(); ++i) {
        Sequence z = prefix(y, i);
        Rational pz = joint_by_paths(c.model, c.policy, z);
        std::vector<Rational> b;
        for (int s0 : c.model.initial_support) b.push_back(c.model.initial[s0] * joint_by_paths(c.model, c.policy, z, s0) / pz);
        auto it = belief_index.emplace(b, static_cast<int>(belief_index.size())).first;
        path.push_back(it->second);
        beliefs.push_back(std::move(b));
      }
      rows.emplace_back(path, target(beliefs));
    }
  const int eps = static_cast<int>(belief_index.size());  // variables: R(b) ..., eps
  CGAL::Quadratic_program<CGAL::Gmpq> lp(CGAL::SMALLER, false, 0, false, 0);
  int r = 0;
  for (const auto& [path, value] : rows) {
    std::map<int, int> count;
    for (int b : path) ++count[b];
    Rational lo = rational_of(&value.backend().data()->left), hi = rational_of(&value.backend().data()->right);
    // sum R - eps <= hi(target)   and   -sum R - eps <= -lo(target)
    for (const auto& [b, k] : count) {
      lp.set_a(b, r, k);
      lp.set_a(b, r + 1, -k);
    }
    lp.set_a(eps, r, -1);
    lp.set_a(eps, r + 1, -1);
    lp.set_b(r, gmpq_of(hi));
    lp.set_b(r + 1, gmpq_of(Rational(-lo)));
    r += 2;
  }
  lp.set_l(eps, true, 0);
  lp.set_c(eps, 1);
  auto s = CGAL::solve_linear_program(lp, CGAL::Gmpq());
  BeliefRewardLp out;
  // eps >= 0 is always feasible with R = 0, so the LP is optimal; eps* is a quotient of Gmpq.
  const auto v = s.objective_value();
  out.eps_star = rational_of(v.numerator()) / rational_of(v.denominator());
  out.beliefs = belief_index.size();
  out.constraints = rows.size();
  return out;
}

Mpfi negative_entropy_bits(const std::vector<std::vector<Rational>>& beliefs) {
  Mpfi h = 0;
  for (const auto& x : beliefs.back())
    if (x != 0) h -= mpfi_of(x) * log_enclosure(x, kClaimPrecisionBits);
  return Mpfi(-h / log(Mpfi(2)));
}

namespace {
ClaimResult check_p1(const std::vector<CheckCase>& cases) {
  ClaimResult r;
  r.id = "P1";
  r.statement = "no belief-based reward R gives sum_{i<=t} R(b_i) = -H(S0|y_{0:t}) on every reachable history";
  r.arithmetic = "exact";
  int infeasible = 0, feasible = 0;
  std::string prop1;
  nlohmann::json certificate;
  for (const auto& c : cases) {
    if (c.horizon > 2 || !c.policy.has_rational_probabilities()) continue;
    BeliefRewardLp lp = belief_reward_lp(c, negative_entropy_bits);
    ++r.cases;
    ++r.comparisons;
    if (lp.eps_star > 0) {
      ++infeasible;
      double d = lp.eps_star.convert_to<double>();
      if (certificate.is_null() || c.label == "prop1.json")
        certificate = {{"case", c.label},       {"horizon", c.horizon},        {"beliefs", lp.beliefs},
                       {"constraints", lp.constraints}, {"eps_star", lp.eps_star.str()}, {"eps_star_approx", d}};
      if (c.label == "prop1.json") {
        std::ostringstream p;
        p << "; on the proof's HMM (prop1.json, T=" << c.horizon << ") eps* = " << d;
        prop1 = p.str();
      }
    } else {
      ++feasible;
    }
  }
  std::ostringstream ev;
  ev << "exact LP (CGAL) on " << r.cases << " cases: no such R on " << infeasible
     << " (eps* > 0 certified); not excluded on " << feasible << " (eps* = 0 within the enclosures)" << prop1;
  r.evidence = ev.str();
  r.verdict = infeasible > 0 ? Verdict::Holds : Verdict::Inconclusive;
  r.counterexample = nullptr;
  if (!certificate.is_null()) r.deviation_upper = certificate["eps_star"].get<std::string>();
  return r;
}

const RegisterCustomClaim kP1(CustomClaim{"P1", "no belief-based reward reproduces -H(S0|y_{0:t})", check_p1}, ClaimScope::AlsoGeneral);
}  // namespace
}  // namespace apx::proofs

// P3.d (Proposition 3, eq. joint_final, the proposition's statement):
//   P_theta(o_{0:t}, a_{0:t}) = P(o_{0:t} | a_{0:t}) / P(o_0 | a_0) * prod_{i=0}^{t} pi_theta(a_i | o_{0:i-1}).
// Left: the sum over state paths of the whole process. Right: the printed formula, with the
// open-loop probabilities as sums over state paths. Cases: every y in Y_theta.
// Scope: also checked on general POMDPs (P(s'|s, a)): the statement does not name the transition matrix.
#include "process.hpp"

namespace apx::proofs {
namespace {
const RegisterRationalClaim kP3d(RationalClaim{
    "P3.d", "P_theta(y) = P(o|a) / P(o_0|a_0) * prod_i pi_theta(a_i | o_{0:i-1})",
    "P_theta(o_{0:t}, a_{0:t}) = P(o_{0:t} | a_{0:t}) / P(o_0 | a_0) * prod_{i=0}^{t} pi_theta(a_i | o_{0:i-1})",
    "left: sum over state paths of the process; right: the formula from open-loop sums over paths", true,
    [](const CheckCase& c, const std::function<bool(Comparison&&)>& emit) {
      for (int t = 0; t <= c.horizon; ++t)
        for (const Sequence& y : all_sequences(c.model, t)) {
          Rational lhs = joint_prefix(c, y, y.actions.size()), first = open_prefix(c, y, 1);
          if (lhs == 0 || first == 0) continue;
          Rational rhs = open_prefix(c, y, y.actions.size()) / first * product(policy_factors(c.policy, y));
          if (!emit(Comparison{sequence_json(c.model, y), lhs, rhs})) return;
        }
    }}, ClaimScope::AlsoGeneral);
}  // namespace
}  // namespace apx::proofs

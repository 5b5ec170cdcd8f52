// P3.e (after Proposition 3, eq. joint_calcu), for s0 in S_0:
//   P_theta(y | s0) = P(o_{0:t} | a_{0:t}, s0) / P(o_0 | a_0, s0) * prod_{i=0}^{t} pi_theta(a_i | o_{0:i-1}).
// Left: the sum over state paths of the process started at s0. Right: the printed formula.
// Scope: also checked on general POMDPs (P(s'|s, a)): the statement does not name the transition matrix.
#include "process.hpp"

namespace apx::proofs {
namespace {
const RegisterRationalClaim kP3e(RationalClaim{
    "P3.e", "P_theta(y|s0) = P(o|a,s0) / P(o_0|a_0,s0) * prod_i pi_theta(a_i | o_{0:i-1})",
    "P_theta(y | s0) = P(o_{0:t} | a_{0:t}, s0) / P(o_0 | a_0, s0) * prod_{i=0}^{t} pi_theta(a_i | o_{0:i-1})",
    "left: sum over state paths of the process from s0; right: the formula from open-loop sums", true,
    [](const CheckCase& c, const std::function<bool(Comparison&&)>& emit) {
      for (int t = 0; t <= c.horizon; ++t)
        for (const Sequence& y : all_sequences(c.model, t))
          for (int s0 : c.model.initial_support) {
            Rational lhs = joint_prefix(c, y, y.actions.size(), s0), first = open_prefix(c, y, 1, s0);
            if (lhs == 0 || first == 0) continue;
            Rational rhs = open_prefix(c, y, y.actions.size(), s0) / first * product(policy_factors(c.policy, y));
            nlohmann::json where = sequence_json(c.model, y);
            where["s0"] = c.model.states[s0];
            if (!emit(Comparison{where, lhs, rhs})) return;
          }
    }}, ClaimScope::AlsoGeneral);
}  // namespace
}  // namespace apx::proofs

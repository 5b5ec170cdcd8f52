// P3.a (proof of Proposition 3, eq. joint_distribution):
//   P_theta(o_{0:t}, a_{0:t}) = prod_{i=1}^{t} P_theta(o_i, a_i | o_{0:i-1}, a_{0:i-1}).
// Left: the sum over state paths of the whole process. Right: the printed product of
// conditionals, each the ratio of two such sums. Cases: every y in Y_theta up to the horizon.
// As printed the product starts at i = 1, so it leaves out P_theta(o_0, a_0).
// Scope: also checked on general POMDPs (P(s'|s, a)): the statement does not name the transition matrix.
#include "process.hpp"

namespace apx::proofs {
namespace {
const RegisterRationalClaim kP3a(RationalClaim{
    "P3.a", "the joint probability of y is the product of its conditionals from i = 1",
    "P_theta(o_{0:t}, a_{0:t}) = prod_{i=1}^{t} P_theta(o_i, a_i | o_{0:i-1}, a_{0:i-1})",
    "left: sum over state paths; right: ratios of prefix probabilities, each a sum over state paths", true,
    [](const CheckCase& c, const std::function<bool(Comparison&&)>& emit) {
      for (int t = 0; t <= c.horizon; ++t)
        for (const Sequence& y : all_sequences(c.model, t)) {
          Rational lhs = joint_prefix(c, y, y.actions.size());
          if (lhs == 0) continue;  // outside Y_theta: the conditionals are undefined
          Rational rhs = 1;
          for (std::size_t i = 1; i < y.actions.size(); ++i) rhs *= joint_prefix(c, y, i + 1) / joint_prefix(c, y, i);
          if (!emit(Comparison{sequence_json(c.model, y), lhs, rhs})) return;
        }
    }}, ClaimScope::AlsoGeneral);
}  // namespace
}  // namespace apx::proofs

// P3.b (proof of Proposition 3, eq. decompos), for 1 <= i <= t:
//   P_theta(o_i, a_i | o_{0:i-1}, a_{0:i-1}) = P(o_i | a_{0:i}, o_{0:i-1}) pi_theta(a_i | o_{0:i-1}).
// Left: the ratio of the process's prefix probabilities. Right: the filter
// sum_s E(o_i | s, a_i) P(s_i = s | past), from sums over state paths, times the policy's factor.
// Scope: also checked on general POMDPs (P(s'|s, a)): the statement does not name the transition matrix.
#include "process.hpp"

namespace apx::proofs {
namespace {
const RegisterRationalClaim kP3b(RationalClaim{
    "P3.b", "each conditional of y splits into the open-loop observation probability and the policy",
    "P_theta(o_i, a_i | o_{0:i-1}, a_{0:i-1}) = P(o_i | a_{0:i}, o_{0:i-1}) pi_theta(a_i | o_{0:i-1})",
    "left: ratio of prefix probabilities of the process; right: the state filter times pi", true,
    [](const CheckCase& c, const std::function<bool(Comparison&&)>& emit) {
      for (int t = 1; t <= c.horizon; ++t)
        for (const Sequence& y : all_sequences(c.model, t))
          for (std::size_t i = 1; i < y.actions.size(); ++i) {
            Rational before = joint_prefix(c, y, i);
            auto filt = filtered_observation(c, y, i);
            if (before == 0 || !filt) continue;
            nlohmann::json where = sequence_json(c.model, y);
            where["i"] = i;
            Comparison cmp{where, joint_prefix(c, y, i + 1) / before, *filt * policy_factors(c.policy, y)[i]};
            if (!emit(std::move(cmp))) return;
          }
    }}, ClaimScope::AlsoGeneral);
}  // namespace
}  // namespace apx::proofs

// T2.b (proof of Theorem 2, eq. bounded-gradient):
//   grad log P_theta(y) = sum_{t=0}^{T} grad log pi_theta(a_t | o_{0:t-1}).
// Left: the jet of the path sum P_theta(y) (path_jets.hpp), gradient over value. Right: the sum
// of the softmax's closed-form ([a=b] - pi_a). Every y in Y_theta.
// Scope: also checked on general POMDPs (P(s'|s, a)): the statement does not name the transition matrix.
#include "path_jets.hpp"

namespace apx::proofs {

void t2b_comparisons(const CheckCase& c, const FactorMaker& make_factor, const Emit& emit) {
  for (const Sequence& y : all_sequences(c.model, c.horizon)) {
    SequenceDerivatives d = policy_weight_derivatives(c.policy, y);
    const Jet j = joint_jet(c.model, c.policy, y, -1, d.params.size(), false, make_factor(d.params, false));
    if (j.v == 0) continue;
    std::vector<Rational> rhs;
    add_log_policy_terms(c.policy, y, d, rhs, nullptr);
    for (std::size_t k = 0; k < d.params.size(); ++k) {
      nlohmann::json where = sequence_json(c.model, y);
      where["theta"] = param_json(c.model, c.policy, d.params[k]);
      if (!emit(Comparison{where, Rational(j.g[k] / j.v), rhs[k]})) return;
    }
  }
}

namespace {
const RegisterRationalClaim kT2b(RationalClaim{
    "T2.b", "grad log P_theta(y) = sum_t grad log pi_theta(a_t | o_{0:t-1})",
    "grad log P_theta(y) = sum_{t=0}^{T} grad log pi_theta(a_t | o_{0:t-1})",
    "left: jet of the path sum P(y), gradient over value; right: sum of the closed-form ([a=b] - pi_a)", true,
    [](const CheckCase& c, const Emit& emit) { t2b_comparisons(c, paper_factor_maker(c.policy), emit); }}, ClaimScope::AlsoGeneral);
}  // namespace
}  // namespace apx::proofs

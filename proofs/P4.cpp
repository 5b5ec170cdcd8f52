// P4 (Proposition 4, eq. two_grads_equals): for y = (o_{0:T}, a_{0:T}),
//   grad log P_theta(y | s0) = grad log P_theta(y) = sum_{t=0}^{T} grad log pi_theta(a_t | o_{0:t-1}),
// the same for every s0. Left: the jets of the path sums P_theta(s0, y) and P_theta(y)
// (path_jets.hpp: the product rule over every factor of every path, the policy's factor from the
// softmax's definition), gradient over value. Right: the sum of the softmax's closed-form
// grad log pi, [a=b] - pi_a. Compared exactly, coordinate by coordinate, for every s0 with
// P_theta(s0, y) > 0 (where the logarithm exists) and for P_theta(y).
// Scope: also checked on general POMDPs (P(s'|s, a)): the statement does not name the transition matrix.
#include "path_jets.hpp"

namespace apx::proofs {

void p4_comparisons(const CheckCase& c, const FactorMaker& make_factor, const Emit& emit) {
  for (const Sequence& y : all_sequences(c.model, c.horizon)) {
    SequenceDerivatives d = policy_weight_derivatives(c.policy, y);  // its params and memory states only
    std::vector<Rational> rhs;
    add_log_policy_terms(c.policy, y, d, rhs, nullptr);
    const PolicyFactor factor = make_factor(d.params, false);
    std::vector<int> starts = c.model.initial_support;
    starts.push_back(-1);  // -1: P_theta(y) itself
    for (int s0 : starts) {
      const Jet j = joint_jet(c.model, c.policy, y, s0, d.params.size(), false, factor);
      if (j.v == 0) continue;
      for (std::size_t k = 0; k < d.params.size(); ++k) {
        nlohmann::json where = sequence_json(c.model, y);
        where["s0"] = s0 < 0 ? "(P_theta(y))" : c.model.states[s0];
        where["theta"] = param_json(c.model, c.policy, d.params[k]);
        if (!emit(Comparison{where, Rational(j.g[k] / j.v), rhs[k]})) return;
      }
    }
  }
}

namespace {
const RegisterRationalClaim kP4(RationalClaim{
    "P4", "grad log P_theta(y|s0) = grad log P_theta(y) = sum_t grad log pi_theta(a_t|o_{0:t-1})",
    "grad log P_theta(y | s0) = grad log P_theta(y) = sum_{t=0}^{T} grad log pi_theta(a_t | o_{0:t-1})",
    "left: jets of the path sums P(s0, y) and P(y) (product rule over every factor of every path), gradient over "
    "value; right: sum of the closed-form ([a=b] - pi_a)",
    true, [](const CheckCase& c, const Emit& emit) { p4_comparisons(c, paper_factor_maker(c.policy), emit); }}, ClaimScope::AlsoGeneral);
}  // namespace
}  // namespace apx::proofs

// T2.e (proof of Theorem 2, eq. bounded-hessian):
//   grad^2 log P_theta(y) = sum_{t=0}^{T} grad^2 log pi_theta(a_t | o_{0:t-1}).
// Left: grad^2 log P = P'' / P - P' P'^T / P^2, with P'' and P' from the second-order jet of the
// path sum P_theta(y) (path_jets.hpp). Right: the sum of the softmax's closed-form
// -pi_a ([a=c] - pi_c) blocks.
// Scope: also checked on general POMDPs (P(s'|s, a)): the statement does not name the transition matrix.
#include "path_jets.hpp"

namespace apx::proofs {

void t2e_comparisons(const CheckCase& c, const FactorMaker& make_factor, const Emit& emit) {
  for (const Sequence& y : all_sequences(c.model, c.horizon)) {
    SequenceDerivatives d = policy_weight_derivatives(c.policy, y);
    const std::size_t n = d.params.size();
    const Jet j = joint_jet(c.model, c.policy, y, -1, n, true, make_factor(d.params, true));
    if (j.v == 0) continue;
    std::vector<Rational> g, h;
    add_log_policy_terms(c.policy, y, d, g, &h);
    for (std::size_t k = 0; k < n; ++k)
      for (std::size_t l = 0; l < n; ++l) {
        nlohmann::json where = sequence_json(c.model, y);
        where["row"] = param_json(c.model, c.policy, d.params[k]);
        where["col"] = param_json(c.model, c.policy, d.params[l]);
        const Rational lhs = j.h[k * n + l] / j.v - j.g[k] * j.g[l] / (j.v * j.v);
        if (!emit(Comparison{where, lhs, h[k * n + l]})) return;
      }
  }
}

namespace {
const RegisterRationalClaim kT2e(RationalClaim{
    "T2.e", "grad^2 log P_theta(y) = sum_t grad^2 log pi_theta(a_t | o_{0:t-1})",
    "grad^2 log P_theta(y) = sum_{t=0}^{T} grad^2 log pi_theta(a_t | o_{0:t-1})",
    "left: P''/P - P'P'^T/P^2 from the second-order jet of the path sum P(y); right: sum of closed-form softmax blocks",
    true, [](const CheckCase& c, const Emit& emit) { t2e_comparisons(c, paper_factor_maker(c.policy), emit); }}, ClaimScope::AlsoGeneral);
}  // namespace
}  // namespace apx::proofs

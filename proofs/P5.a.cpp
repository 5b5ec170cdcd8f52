// P5.a (Proposition 5): for every y in Y_theta, grad log P_theta(s0 | y) = 0.
// Left: grad log P_theta(s0 | y) = grad P(s0, y) / P(s0, y) - grad P(y) / P(y), from the jets of
// the two path sums (path_jets.hpp: the product rule over every factor of every path; no
// factorisation P(s0, y) = mu W F is assumed). Right: 0. Checked for every s0 with
// P_theta(s0 | y) > 0: where it is 0 the logarithm does not exist, and the printed claim does
// not say what it means there.
// Scope: also checked on general POMDPs (P(s'|s, a)): the statement does not name the transition matrix.
#include "path_jets.hpp"

namespace apx::proofs {

void posterior_comparisons(const CheckCase& c, const FactorMaker& make_factor, const Emit& emit,
                           const std::function<Rational(const Jet&, const Jet&, std::size_t)>& lhs) {
  for (const Sequence& y : all_sequences(c.model, c.horizon)) {
    const std::vector<int> params = policy_weight_derivatives(c.policy, y).params;
    const PolicyFactor factor = make_factor(params, false);
    const Jet py = joint_jet(c.model, c.policy, y, -1, params.size(), false, factor);
    if (py.v == 0) continue;
    for (int s0 : c.model.initial_support) {
      const Jet joint = joint_jet(c.model, c.policy, y, s0, params.size(), false, factor);
      if (joint.v == 0) continue;
      for (std::size_t k = 0; k < params.size(); ++k) {
        nlohmann::json where = sequence_json(c.model, y);
        where["s0"] = c.model.states[s0];
        where["theta"] = param_json(c.model, c.policy, params[k]);
        if (!emit(Comparison{where, lhs(joint, py, k), Rational(0)})) return;
      }
    }
  }
}

void p5a_comparisons(const CheckCase& c, const FactorMaker& make_factor, const Emit& emit) {
  posterior_comparisons(c, make_factor, emit, [](const Jet& joint, const Jet& py, std::size_t k) {
    return Rational(joint.g[k] / joint.v - py.g[k] / py.v);  // grad log P(s0, y) - grad log P(y)
  });
}

namespace {
const RegisterRationalClaim kP5a(RationalClaim{
    "P5.a", "for every y in Y_theta, grad log P_theta(s0 | y) = 0", "grad_theta log P_theta(s0 | y) = 0",
    "left: grad P(s0,y)/P(s0,y) - grad P(y)/P(y) from jets of the path sums; right: 0", true,
    [](const CheckCase& c, const Emit& emit) { p5a_comparisons(c, paper_factor_maker(c.policy), emit); }}, ClaimScope::AlsoGeneral);
}  // namespace
}  // namespace apx::proofs

// P5.b (Proposition 5): when P_theta(s0 | y) != 0, grad P_theta(s0 | y) = 0.
// Left: the quotient rule (grad P(s0, y) P(y) - P(s0, y) grad P(y)) / P(y)^2 on the jets of the
// two path sums (for_each_posterior_jet in P5.a.cpp; path_jets.hpp). Right: 0.
#include "path_jets.hpp"

namespace apx::proofs {
void for_each_posterior_jet(const CheckCase& c, const FactorMaker& make_factor,
                            const std::function<bool(const Sequence&, const std::vector<int>&, int, const Jet&,
                                                     const Jet&)>& fn);

void p5b_comparisons(const CheckCase& c, const FactorMaker& make_factor, const Emit& emit) {
  for_each_posterior_jet(c, make_factor, [&](const Sequence& y, const std::vector<int>& params, int s0, const Jet& joint,
                                             const Jet& py) {
    for (std::size_t k = 0; k < params.size(); ++k) {
      nlohmann::json where = sequence_json(c.model, y);
      where["s0"] = c.model.states[s0];
      where["theta"] = param_json(c.model, c.policy, params[k]);
      const Rational g = (joint.g[k] * py.v - joint.v * py.g[k]) / (py.v * py.v);
      if (!emit(Comparison{where, g, Rational(0)})) return false;
    }
    return true;
  });
}

namespace {
const RegisterRationalClaim kP5b(RationalClaim{
    "P5.b", "when P_theta(s0 | y) != 0, grad P_theta(s0 | y) = 0", "grad_theta P_theta(s0 | y) = 0",
    "left: quotient rule on the jets of the path sums P(s0, y) and P(y); right: 0", true,
    [](const CheckCase& c, const Emit& emit) { p5b_comparisons(c, paper_factor_maker(c.policy), emit); }});
}  // namespace
}  // namespace apx::proofs

// P5.a (Proposition 5): for every y in Y_theta, grad log P_theta(s0 | y) = 0.
// Left: P_theta(s0 | y) = P_theta(s0, y) / P_theta(y), both sums over state paths; the gradient
// by the quotient rule on their product-rule gradients, divided by P_theta(s0 | y). Right: 0.
// Checked for every s0 with P_theta(s0 | y) > 0: where it is 0 the logarithm does not exist,
// and the printed claim does not say what it means there.
#include "gradients.hpp"

namespace apx::proofs {

// Calls back (s0, P(s0|y), grad P(s0|y)) for every y in Y_theta and s0 with P(s0, y) > 0.
void posterior_gradients(const CheckCase& c,
                         const std::function<bool(const Sequence&, const SequenceDerivatives&, int, const Rational&,
                                                  const std::vector<Rational>&)>& fn) {
  for (const Sequence& y : all_sequences(c.model, c.horizon)) {
    SequenceDerivatives d = policy_weight_derivatives(c.policy, y);
    Rational py = joint_by_paths(c.model, c.policy, y);
    if (py == 0) continue;
    Rational fy = open_loop_by_paths(c.model, y);
    for (int s0 : c.model.initial_support) {
      Rational f = open_loop_by_paths(c.model, y, s0), mu = c.model.initial[s0];
      Rational joint = mu * joint_by_paths(c.model, c.policy, y, s0);
      if (joint == 0) continue;
      std::vector<Rational> g(d.params.size());
      for (std::size_t k = 0; k < g.size(); ++k) {
        Rational djoint = mu * d.dw[k] * f, dpy = d.dw[k] * fy;
        g[k] = (djoint * py - joint * dpy) / (py * py);
      }
      if (!fn(y, d, s0, Rational(joint / py), g)) return;
    }
  }
}

namespace {
const RegisterRationalClaim kP5a(RationalClaim{
    "P5.a", "for every y in Y_theta, grad log P_theta(s0 | y) = 0",
    "grad_theta log P_theta(s0 | y) = 0", "left: quotient rule on path-sum gradients, over P(s0|y); right: 0", true,
    [](const CheckCase& c, const std::function<bool(Comparison&&)>& emit) {
      posterior_gradients(c, [&](const Sequence& y, const SequenceDerivatives& d, int s0, const Rational& post,
                                 const std::vector<Rational>& g) {
        for (std::size_t k = 0; k < g.size(); ++k) {
          nlohmann::json where = sequence_json(c.model, y);
          where["s0"] = c.model.states[s0];
          where["theta"] = param_json(c.model, c.policy, d.params[k]);
          if (!emit(Comparison{where, Rational(g[k] / post), Rational(0)})) return false;
        }
        return true;
      });
    }});
}  // namespace
}  // namespace apx::proofs

// P5.b (Proposition 5): when P_theta(s0 | y) != 0, grad P_theta(s0 | y) = 0.
// Left: the quotient rule on the product-rule gradients of the path sums P_theta(s0, y) and
// P_theta(y) (posterior_gradients in P5.a.cpp). Right: 0.
#include "gradients.hpp"

namespace apx::proofs {
void posterior_gradients(const CheckCase& c,
                         const std::function<bool(const Sequence&, const SequenceDerivatives&, int, const Rational&,
                                                  const std::vector<Rational>&)>& fn);
namespace {
const RegisterRationalClaim kP5b(RationalClaim{
    "P5.b", "when P_theta(s0 | y) != 0, grad P_theta(s0 | y) = 0", "grad_theta P_theta(s0 | y) = 0",
    "left: quotient rule on path-sum gradients; right: 0", true,
    [](const CheckCase& c, const std::function<bool(Comparison&&)>& emit) {
      posterior_gradients(c, [&](const Sequence& y, const SequenceDerivatives& d, int s0, const Rational&,
                                 const std::vector<Rational>& g) {
        for (std::size_t k = 0; k < g.size(); ++k) {
          nlohmann::json where = sequence_json(c.model, y);
          where["s0"] = c.model.states[s0];
          where["theta"] = param_json(c.model, c.policy, d.params[k]);
          if (!emit(Comparison{where, g[k], Rational(0)})) return false;
        }
        return true;
      });
    }});
}  // namespace
}  // namespace apx::proofs

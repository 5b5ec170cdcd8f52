// T2.e (proof of Theorem 2, eq. bounded-hessian):
//   grad^2 log P_theta(y) = sum_{t=0}^{T} grad^2 log pi_theta(a_t | o_{0:t-1}).
// Left: grad^2 log P = P'' / P - P' P'^T / P^2, with P'' and P' the product-rule derivatives of
// the path sum P_theta(y). Right: the sum of the softmax's -pi_a ([a=c] - pi_c) blocks.
#include "gradients.hpp"

namespace apx::proofs {
namespace {
const RegisterRationalClaim kT2e(RationalClaim{
    "T2.e", "grad^2 log P_theta(y) = sum_t grad^2 log pi_theta(a_t | o_{0:t-1})",
    "grad^2 log P_theta(y) = sum_{t=0}^{T} grad^2 log pi_theta(a_t | o_{0:t-1})",
    "left: P''/P - P'P'^T/P^2 from product-rule derivatives of the path sum; right: sum of softmax blocks", true,
    [](const CheckCase& c, const std::function<bool(Comparison&&)>& emit) {
      for_each_reachable(c, [&](const Sequence& y, const Rational& py, const SequenceDerivatives& d, const Rational& fy) {
        std::vector<Rational> g, h;
        add_log_policy_terms(c.policy, y, d, g, &h);
        const std::size_t n = d.params.size();
        for (std::size_t k = 0; k < n; ++k)
          for (std::size_t l = 0; l < n; ++l) {
            Rational p1k = d.dw[k] * fy, p1l = d.dw[l] * fy, p2 = d.d2w[k * n + l] * fy;
            nlohmann::json where = sequence_json(c.model, y);
            where["row"] = param_json(c.model, c.policy, d.params[k]);
            where["col"] = param_json(c.model, c.policy, d.params[l]);
            if (!emit(Comparison{where, Rational(p2 / py - p1k * p1l / (py * py)), h[k * n + l]})) return false;
          }
        return true;
      });
    }});
}  // namespace
}  // namespace apx::proofs

// T2.b (proof of Theorem 2, eq. bounded-gradient):
//   grad log P_theta(y) = sum_{t=0}^{T} grad log pi_theta(a_t | o_{0:t-1}).
// Left: the product-rule gradient of the path sum P_theta(y), divided by P_theta(y). Right: the
// sum of the softmax's ([a=b] - pi_a). Every y in Y_theta.
#include "gradients.hpp"

namespace apx::proofs {
namespace {
const RegisterRationalClaim kT2b(RationalClaim{
    "T2.b", "grad log P_theta(y) = sum_t grad log pi_theta(a_t | o_{0:t-1})",
    "grad log P_theta(y) = sum_{t=0}^{T} grad log pi_theta(a_t | o_{0:t-1})",
    "left: product-rule gradient of the path sum over its value; right: sum of ([a=b] - pi_a)", true,
    [](const CheckCase& c, const std::function<bool(Comparison&&)>& emit) {
      for_each_reachable(c, [&](const Sequence& y, const Rational& py, const SequenceDerivatives& d, const Rational& fy) {
        std::vector<Rational> rhs;
        add_log_policy_terms(c.policy, y, d, rhs, nullptr);
        for (std::size_t k = 0; k < d.params.size(); ++k) {
          nlohmann::json where = sequence_json(c.model, y);
          where["theta"] = param_json(c.model, c.policy, d.params[k]);
          if (!emit(Comparison{where, Rational(d.dw[k] * fy / py), rhs[k]})) return false;
        }
        return true;
      });
    }});
}  // namespace
}  // namespace apx::proofs

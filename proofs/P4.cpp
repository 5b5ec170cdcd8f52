// P4 (Proposition 4, eq. two_grads_equals): for y = (o_{0:T}, a_{0:T}),
//   grad log P_theta(y | s0) = grad log P_theta(y) = sum_{t=0}^{T} grad log pi_theta(a_t | o_{0:t-1}),
// the same for every s0. Left: P_theta(y | s0) and P_theta(y) as sums over state paths of the
// process, their gradients by the product rule (gradients.hpp), divided by the value. Right: the
// sum of the softmax's grad log pi. Compared exactly, coordinate by coordinate, for every s0 with
// P_theta(y | s0) > 0 (where the logarithm exists).
#include "gradients.hpp"

namespace apx::proofs {
namespace {
const RegisterRationalClaim kP4(RationalClaim{
    "P4", "grad log P_theta(y|s0) = grad log P_theta(y) = sum_t grad log pi_theta(a_t|o_{0:t-1})",
    "grad log P_theta(y | s0) = grad log P_theta(y) = sum_{t=0}^{T} grad log pi_theta(a_t | o_{0:t-1})",
    "left: product-rule gradients of the path sums; right: sum of ([a=b] - pi_a)", true,
    [](const CheckCase& c, const std::function<bool(Comparison&&)>& emit) {
      for (const Sequence& y : all_sequences(c.model, c.horizon)) {
        SequenceDerivatives d = policy_weight_derivatives(c.policy, y);
        if (d.w == 0) continue;
        std::vector<Rational> rhs;
        add_log_policy_terms(c.policy, y, d, rhs, nullptr);
        // P_theta(y | s0) = W * F(s0) with F the path sum of the model's factors; its gradient W' F.
        std::vector<int> starts = c.model.initial_support;
        starts.push_back(-1);  // -1: P_theta(y) itself
        for (int s0 : starts) {
          Rational f = open_loop_by_paths(c.model, y, s0);
          if (f == 0) continue;
          Rational value = joint_by_paths(c.model, c.policy, y, s0);
          for (std::size_t k = 0; k < d.params.size(); ++k) {
            nlohmann::json where = sequence_json(c.model, y);
            where["s0"] = s0 < 0 ? "(P_theta(y))" : c.model.states[s0];
            where["theta"] = param_json(c.model, c.policy, d.params[k]);
            if (!emit(Comparison{where, Rational(d.dw[k] * f / value), rhs[k]})) return;
          }
        }
      }
    }});
}  // namespace
}  // namespace apx::proofs

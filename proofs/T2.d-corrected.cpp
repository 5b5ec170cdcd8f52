// T2.d-corrected (not in the paper; a corrected form of the Hessian display T2.d).
// Derivation: H = sum_y W(y) c(y) with W = prod_t pi(a_t | q_t) and c(y) = -sum_s0 F_s0 log(F_s0/F)
// free of theta (P_theta(s0, y) = mu0 W F_s0). So grad^2 H = sum_y c(y) W''(y), and since
// W''/W = grad^2 log W + grad log W grad log W^T,
//   grad^2 H = E_y[ H(S0|Y=y) ( grad^2 log P_theta(y) + grad log P_theta(y) grad log P_theta(y)^T ) ].
// T2.d as printed drops the outer-product term: differentiating E_y[.] also differentiates P_theta(y).
// Left: the engine's certified Hessian. Right: this expectation over every y, MPFI, in nats.
// Scope: also checked on general POMDPs (P(s'|s, a)): the statement does not name the transition matrix.
#include "expectations.hpp"

namespace apx::proofs {
namespace {
const RegisterIntervalClaim kT2dCorrected(IntervalClaim{
    "T2.d-corrected", "grad^2 H = E_y[ H(y) (grad^2 log P(y) + grad log P(y) grad log P(y)^T) ]",
    "grad^2 H(S0|Y; theta) = E_y [ H(S0|Y=y) ( grad^2 log P_theta(y) + grad log P_theta(y) grad log P_theta(y)^T ) ]",
    "left: the engine's certified Hessian; right: the expectation over all y, MPFI",
    [](const CheckCase& c, const std::function<bool(IntervalComparison&&)>& emit) {
      EngineResult r = engine_result(c, true);
      auto terms = sequence_terms(c);
      const int D = c.policy.n_params();
      for (int i = 0; i < D; ++i)
        for (int l = 0; l < D; ++l) {
          Mpfi rhs = 0;
          for (const auto& t : terms) {
            int a = local_index(t.d, i), b = local_index(t.d, l);
            if (a < 0 || b < 0) continue;
            const std::size_t n = t.d.params.size();
            // grad^2 log W + grad log W grad log W^T = W'' / W
            rhs += t.py * t.d.d2w[a * n + b] / t.d.w * t.entropy;
          }
          nlohmann::json where = {{"row", param_json(c.model, c.policy, i)}, {"col", param_json(c.model, c.policy, l)}};
          if (!emit(IntervalComparison{where, mpfi_of(r.hessian[static_cast<std::size_t>(i) * D + l]), rhs})) return;
        }
    }}, ClaimScope::AlsoGeneral);
}  // namespace
}  // namespace apx::proofs

// T2.c (proof of Theorem 2): ||grad H|| <= beta, beta = max_{y in Y_theta} || H(S0|Y=y) grad log P_theta(y) ||_inf.
// The norm of grad H is not named; the proof bounds the expectation coordinate by coordinate,
// so the check reads it as the max norm. Left: max_i |dH/dtheta_i| from the engine's certified
// gradient. Right: beta over every y, with grad log P = W'/W by the product rule, MPFI (nats).
// Scope: also checked on general POMDPs (P(s'|s, a)): the statement does not name the transition matrix.
#include "expectations.hpp"

namespace apx::proofs {
namespace {
const RegisterIntervalClaim kT2c(IntervalClaim{
    "T2.c", "||grad H||_inf <= max_y ||H(S0|Y=y) grad log P_theta(y)||_inf",
    "||grad H|| <= beta, beta = max_{y in Y_theta} || H(S0|Y=y; theta) grad log P_theta(y) ||_inf",
    "left: the engine's certified gradient, max norm; right: the maximum over all y, MPFI",
    [](const CheckCase& c, const std::function<bool(IntervalComparison&&)>& emit) {
      const MpfiPrecision precision(kClaimPrecisionBits);
      EngineResult r = engine_result(c, false);
      Mpfi lhs = 0, beta = 0;
      for (const auto& e : r.gradient) lhs = interval_max(lhs, abs(mpfi_of(e)));
      for (const auto& t : sequence_terms(c))
        for (std::size_t k = 0; k < t.d.params.size(); ++k)
          beta = interval_max(beta, abs(Mpfi(t.entropy * t.d.dw[k] / t.d.w)));
      emit(IntervalComparison{nlohmann::json::object(), lhs, beta});
    },
    true}, ClaimScope::AlsoGeneral);
}  // namespace
}  // namespace apx::proofs

// T1 (Theorem 1, eq. entropy-grad-expectation):
//   grad H(S0 | Y; theta) = E_{y ~ M_theta} [ H(S0 | Y = y; theta) grad log P_theta(y) ].
// Left: apx's engine (exact arithmetic, the definition of H differentiated as jets), as a
// certified enclosure. Right: the sum over every y in Y_theta of P_theta(y) H(S0|Y=y)
// (W'/W)(y), with P_theta from sums over state paths, W' by the product rule, and MPFI
// logarithms. Compared for every logit theta_{q,a}, in nats.
// Scope: also checked on general POMDPs (P(s'|s, a)): the statement does not name the transition matrix.
#include "expectations.hpp"

namespace apx::proofs {
namespace {
const RegisterIntervalClaim kT1(IntervalClaim{
    "T1", "grad H(S0|Y) = E_y[ H(S0|Y=y) grad log P_theta(y) ]",
    "grad H(S0 | Y; theta) = E_{y ~ M_theta} [ H(S0 | Y = y; theta) grad log P_theta(y) ]",
    "left: the engine's certified gradient; right: the expectation over all y, MPFI",
    [](const CheckCase& c, const std::function<bool(IntervalComparison&&)>& emit) {
      EngineResult r = engine_result(c, false);
      auto terms = sequence_terms(c);
      for (int i = 0; i < c.policy.n_params(); ++i) {
        Mpfi rhs = 0;
        for (const auto& t : terms) {
          int k = local_index(t.d, i);
          if (k >= 0) rhs += t.py * t.d.dw[k] / t.d.w * t.entropy;
        }
        nlohmann::json where = {{"theta", param_json(c.model, c.policy, i)}};
        if (!emit(IntervalComparison{where, mpfi_of(r.gradient[i]), rhs})) return;
      }
    }}, ClaimScope::AlsoGeneral);
}  // namespace
}  // namespace apx::proofs

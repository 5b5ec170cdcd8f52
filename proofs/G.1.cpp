// G.1 (the gradient expansion before Proposition 4, eq. HMM_gradient_entropy, first right side):
//   grad H = - sum_{y in Y_theta} sum_{s0} [ grad P(s0, y) log P(s0 | y) + P(s0, y) grad log P(s0 | y) ].
// Left: the engine's certified gradient. Right: the printed sum over every y in Y_theta and s0
// with P(s0, y) > 0 (the other terms vanish), from path sums, product and quotient rules, MPFI
// logarithms (nats).
// Scope: also checked on general POMDPs (P(s'|s, a)): the statement does not name the transition matrix.
#include "expectations.hpp"

namespace apx::proofs {
namespace {
const RegisterIntervalClaim kG1(IntervalClaim{
    "G.1", "grad H = -sum_{y,s0} [grad P(s0,y) log P(s0|y) + P(s0,y) grad log P(s0|y)]",
    "grad H = - sum_y sum_s0 [ grad P(s0,y) log P(s0|y) + P(s0,y) grad log P(s0|y) ]",
    "left: the engine's certified gradient; right: the printed sum, MPFI",
    [](const CheckCase& c, const std::function<bool(IntervalComparison&&)>& emit) {
      compare_gradient_sum(c, emit, [](const PosteriorTerm& p, std::size_t k) {
        return Mpfi(p.djoint[k] * log_enclosure(p.post, kClaimPrecisionBits) + p.joint * p.dpost[k] / mpfi_of(p.post));
      });
    }}, ClaimScope::AlsoGeneral);
}  // namespace
}  // namespace apx::proofs

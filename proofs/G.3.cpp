// G.3 (eq. HMM_gradient_entropy, third right side):
//   grad H = - sum_y P(y) sum_s0 [ log P(s0|y) grad P(s0|y) + P(s0|y) log P(s0|y) grad log P(y) + grad P(s0|y) ].
// Left: the engine's certified gradient. Right: the printed sum over y in Y_theta and s0 with
// P(s0, y) > 0, from path sums, product and quotient rules, MPFI logarithms (nats).
// Scope: also checked on general POMDPs (P(s'|s, a)): the statement does not name the transition matrix.
#include "expectations.hpp"

namespace apx::proofs {
namespace {
const RegisterIntervalClaim kG3(IntervalClaim{
    "G.3", "grad H = -sum_y P(y) sum_s0 [log P(s0|y) grad P(s0|y) + P(s0|y) log P(s0|y) grad log P(y) + grad P(s0|y)]",
    "grad H = - sum_y P(y) sum_s0 [ log P(s0|y) grad P(s0|y) + P(s0|y) log P(s0|y) grad log P(y) + grad P(s0|y) ]",
    "left: the engine's certified gradient; right: the printed sum, MPFI",
    [](const CheckCase& c, const std::function<bool(IntervalComparison&&)>& emit) {
      compare_gradient_sum(c, emit, [](const PosteriorTerm& p, std::size_t k) {
        const Mpfi& py = p.seq->py;
        Mpfi logp = log_enclosure(p.post, kClaimPrecisionBits);
        Mpfi glogpy = p.dpy[k] / py;
        return Mpfi(py * (logp * p.dpost[k] + mpfi_of(p.post) * glogpy * logp + p.dpost[k]));
      });
    }}, ClaimScope::AlsoGeneral);
}  // namespace
}  // namespace apx::proofs

// T2.a (proof of Theorem 2, eq. jensen): H(S0 | Y = y; theta) <= log |S_0| for every y.
// Left: -sum_s0 P(s0|y) log P(s0|y) with the posterior from path sums and MPFI logarithms.
// Right: log |S_0|. An inequality: refuted only when the left side certainly exceeds the right;
// equality (a uniform posterior) is certified to the catalogue's width.
// Scope: also checked on general POMDPs (P(s'|s, a)): the statement does not name the transition matrix.
#include "expectations.hpp"

namespace apx::proofs {
namespace {
const RegisterIntervalClaim kT2a(IntervalClaim{
    "T2.a", "H(S0 | Y = y) <= log |S_0| for every y", "H(S0 | Y = y; theta) <= log |S_0|",
    "left: posterior entropy from path sums, MPFI; right: log |S_0|",
    [](const CheckCase& c, const std::function<bool(IntervalComparison&&)>& emit) {
      const MpfiPrecision precision(kClaimPrecisionBits);
      Mpfi bound = log(mpfi_of(Rational(static_cast<long>(c.model.initial_support.size()))));
      for (const auto& t : sequence_terms(c))
        if (!emit(IntervalComparison{sequence_json(c.model, t.y), t.entropy, bound})) return;
    },
    true}, ClaimScope::AlsoGeneral);
}  // namespace
}  // namespace apx::proofs

// P5.b (Proposition 5): when P_theta(s0 | y) != 0, grad P_theta(s0 | y) = 0.
// Left: the quotient rule (grad P(s0, y) P(y) - P(s0, y) grad P(y)) / P(y)^2 on the jets of the
// two path sums (posterior_comparisons in P5.a.cpp; path_jets.hpp). Right: 0.
// Scope: also checked on general POMDPs (P(s'|s, a)): the statement does not name the transition matrix.
#include "path_jets.hpp"

namespace apx::proofs {
void p5b_comparisons(const CheckCase& c, const FactorMaker& make_factor, const Emit& emit) {
  posterior_comparisons(c, make_factor, emit, [](const Jet& joint, const Jet& py, std::size_t k) {
    return Rational((joint.g[k] * py.v - joint.v * py.g[k]) / (py.v * py.v));  // the quotient rule
  });
}

namespace {
const RegisterRationalClaim kP5b(RationalClaim{
    "P5.b", "when P_theta(s0 | y) != 0, grad P_theta(s0 | y) = 0", "grad_theta P_theta(s0 | y) = 0",
    "left: quotient rule on the jets of the path sums P(s0, y) and P(y); right: 0", true,
    [](const CheckCase& c, const Emit& emit) { p5b_comparisons(c, paper_factor_maker(c.policy), emit); }}, ClaimScope::AlsoGeneral);
}  // namespace
}  // namespace apx::proofs

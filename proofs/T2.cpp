// T2 (Theorem 2) for the softmax finite-memory class of Section V, with explicit constants.
// Derivation (logarithms in the entropy's base; |S0| initial states; T the horizon):
//   grad H = E_y[ H(S0|Y=y) grad log P_theta(y) ]                         (T1, which holds)
//   ||grad log P_theta(y)||_2 <= sum_t ||grad log pi(a_t|q_t)||_2 <= (T+1) sqrt 2   (S.1)
//   H(S0|Y=y) <= log |S0|                                                 (T2.a)
//   => ||grad H||_2 <= L0 = log|S0| (T+1) sqrt 2.
//   grad^2 H = E_y[ H(S0|Y=y) (grad^2 log P + grad log P grad log P^T) ]  (T2.d-corrected)
//   ||grad^2 log P||_2 <= sum_t ||grad^2 log pi||_F <= T+1 (S.1), ||g g^T||_2 = ||g||^2 <= 2 (T+1)^2
//   => ||grad^2 H||_2 <= L1 = log|S0| ((T+1) + 2 (T+1)^2), so grad H is L1-Lipschitz.
// The constants do not depend on the policy's size: each y touches one row per step.
// Check: the engine's certified gradient and Hessian (interval arithmetic, MPFI 128 bits) at
// random logits of magnitude up to 1 and up to 10 (near-deterministic rows), on the cases'
// models; ||grad H||_2 and the Frobenius norm (>= the spectral norm) against L0 and L1.
// Tightness: the largest observed norm over the bound.
// Scope: also checked on general POMDPs (P(s'|s, a)): the statement does not name the transition matrix.
#include <random>
#include <sstream>

#include "T2.hpp"

namespace apx::proofs {
namespace {
Mpfi square(const Mpfi& x) {  // mpfi_sqr: [0, ...] when x straddles 0, unlike x * x
  Mpfi r;
  mpfi_sqr(r.backend().data(), x.backend().data());
  return r;
}

}  // namespace

ClaimResult check_lipschitz(const std::vector<CheckCase>& cases, const LipschitzBound& bound0,
                            const LipschitzBound& bound1) {
  ClaimResult r;
  r.id = "T2";
  r.statement = "||grad H||_2 <= L0 = log|S0| (T+1) sqrt 2 and ||grad^2 H||_2 <= L1 = log|S0| ((T+1) + 2 (T+1)^2)";
  r.arithmetic = "interval";
  double tight0 = 0, tight1 = 0;
  for (const auto& c : cases) {
    if (c.horizon > 2 || c.policy.n_params() > 40 || c.model.initial_support.size() < 2) continue;
    std::mt19937_64 rng(static_cast<std::uint64_t>(r.cases) * 7919u + 3);
    for (int scale : {1, 10}) {
      Policy p = c.policy;
      p.param = Parameterization::Logits;
      std::uniform_int_distribution<int> u(-1000, 1000);
      for (auto& row : p.values)
        for (auto& x : row) x = Rational(u(rng) * scale, 1000);
      EngineOptions o;
      o.horizon = c.horizon;
      o.arithmetic = Arithmetic::Interval;
      o.precision_bits = 128;
      o.mode = Mode::Tree;
      o.hessian = true;
      o.log2 = false;
      o.derivatives = Derivatives::Jets;  // the independent reference: no identity of the paper
      EngineResult e = evaluate(c.model, p, o);
      const MpfiPrecision precision(kClaimPrecisionBits);
      Mpfi g2 = 0, h2 = 0;
      for (const auto& x : e.gradient) g2 += square(mpfi_of(x));
      for (const auto& x : e.hessian) h2 += square(mpfi_of(x));
      const Mpfi logS = log(mpfi_of(Rational(static_cast<long>(c.model.initial_support.size()))));
      const Mpfi T1 = c.horizon + 1;
      const Mpfi L0 = bound0(logS, T1), L1 = bound1(logS, T1);
      const Enclosure n0 = enclosure_of(sqrt(g2)), n1 = enclosure_of(sqrt(h2)), b0 = enclosure_of(L0), b1 = enclosure_of(L1);
      ++r.comparisons;
      tight0 = std::max(tight0, n0.hi / b0.lo);
      tight1 = std::max(tight1, n1.hi / b1.lo);
      if ((n0.lo > b0.hi || n1.lo > b1.hi) && r.counterexample.is_null()) {
        r.counterexample = {{"case", c.label},       {"horizon", c.horizon},
                            {"model", model_to_json(c.model)}, {"policy", policy_to_json(p, c.model)},
                            {"grad_norm", n0.upper}, {"L0", b0.lower},
                            {"hessian_frobenius", n1.upper}, {"L1", b1.lower}};
      }
      if (n0.hi > b0.lo || n1.hi > b1.lo) r.verdict = Verdict::Inconclusive;  // undecided unless below for sure
    }
    ++r.cases;
  }
  std::ostringstream ev;
  ev.precision(3);
  ev << r.comparisons << " random logit policies (magnitudes 1 and 10) on " << r.cases
     << " cases: tightness (largest norm / bound) " << tight0 << " for L0, " << tight1
     << " for L1 (Frobenius norm; certified)";
  r.evidence = ev.str();
  if (!r.counterexample.is_null())
    r.verdict = Verdict::Refuted;
  else if (r.comparisons > 0 && tight0 <= 1 && tight1 <= 1)
    r.verdict = Verdict::Holds;
  return r;
}

Mpfi lipschitz_l0(const Mpfi& logS, const Mpfi& T1) { return logS * T1 * sqrt(Mpfi(2)); }
Mpfi lipschitz_l1(const Mpfi& logS, const Mpfi& T1) { return logS * (T1 + 2 * T1 * T1); }

namespace {
const RegisterCustomClaim kT2(CustomClaim{"T2", "Lipschitz constants L0, L1 for the softmax class",
                                          [](const std::vector<CheckCase>& cases) {
                                            return check_lipschitz(cases, lipschitz_l0, lipschitz_l1);
                                          }}, ClaimScope::AlsoGeneral);
}  // namespace
}  // namespace apx::proofs

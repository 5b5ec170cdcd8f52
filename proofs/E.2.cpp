// E.2 (Section IV): the entropy estimate (1/M) sum_k H(S0 | Y = y_k) is unbiased for H(S0|Y; theta).
// Estimates: apx::sample_estimate (the paper's estimator). Exact value: the engine's certified
// enclosure (its midpoint; the enclosure is narrower than 1e-30). See estimator.hpp.
// Scope: also checked on general POMDPs (P(s'|s, a)): the statement does not name the transition matrix.
#include "estimator.hpp"

namespace apx::proofs {
namespace {
const RegisterCustomClaim kE2(CustomClaim{
    "E.2", "the sampled entropy estimate is unbiased for H(S0|Y), with error ~ 1/sqrt(M)",
    [](const std::vector<CheckCase>& cases) {
      return check_estimator(
          "E.2", "the sampled entropy estimate is unbiased for H(S0|Y), with error ~ 1/sqrt(M)", cases,
          [](const CheckCase& c, int M, std::uint64_t seed) {
            return std::vector<double>{sample_estimate(c.model, c.policy, sampler_options(c, M, seed, false)).entropy};
          },
          [](const CheckCase& c) {
            EngineResult r = engine_result(c, false);
            return std::vector<double>{0.5 * (r.entropy.lo + r.entropy.hi)};
          });
    }}, ClaimScope::AlsoGeneral);
}  // namespace
}  // namespace apx::proofs

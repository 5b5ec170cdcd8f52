// E.1 (Section IV): grad_hat H = -(1/M) sum_k sum_s0 P(s0|y_k) log P(s0|y_k) grad log P_theta(y_k)
// is unbiased for grad H, with error shrinking like 1/sqrt(M). Estimates: apx::sample_estimate
// (the paper's estimator). Exact value: the engine's certified gradient. See estimator.hpp.
// Scope: also checked on general POMDPs (P(s'|s, a)): the statement does not name the transition matrix.
#include "estimator.hpp"

namespace apx::proofs {
namespace {
const RegisterCustomClaim kE1(CustomClaim{
    "E.1", "the sampled gradient estimate is unbiased for grad H, with error ~ 1/sqrt(M)",
    [](const std::vector<CheckCase>& cases) {
      return check_estimator(
          "E.1", "the sampled gradient estimate is unbiased for grad H, with error ~ 1/sqrt(M)", cases,
          [](const CheckCase& c, int M, std::uint64_t seed) {
            return sample_estimate(c.model, c.policy, sampler_options(c, M, seed, true)).gradient;
          },
          [](const CheckCase& c) {
            EngineResult r = engine_result(c, false);
            std::vector<double> g;
            for (const auto& e : r.gradient) g.push_back(0.5 * (e.lo + e.hi));
            return g;
          });
    }}, ClaimScope::AlsoGeneral);
}  // namespace
}  // namespace apx::proofs

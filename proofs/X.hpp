// The experiment's claims X.1 and X.3 as functions of their inputs, so that the tests can run
// each decision on a synthetic run that must be refuted and one that must not.
#pragma once
#include <string>
#include <vector>

#include "apx/claims/claims.hpp"
#include "apx/model/model.hpp"
#include "apx/model/policy.hpp"

namespace apx::proofs {

// X.1's procedure: the paper's algorithm (train_policy from logits uniform in [0, 1) of `seed`),
// then the final policy's H from `final_samples` trajectories (seed 7). "About `claimed`" is
// read as within 10%: REFUTED when the 99.9% interval lies outside claimed +- 10%, HOLDS when
// inside, INCONCLUSIVE otherwise. `label` names the model in the evidence and counterexample.
struct X1Run {
  int memory = 2, horizon = 10, samples = 2000, iterations = 2000;
  double step = 0.5;
  std::uint64_t seed = 1;
  int final_samples = 200000;
  double claimed = 0.22;
};
ClaimResult check_x1_run(const Model& m, const std::string& label, const X1Run& run);

// X.3's procedure for one policy: for each type k, the certified expected posterior
// E[P(S0 = k | Y_{0:T}) | S0 = k] and, over `samples` trajectories from type k (seeds 31 + k),
// how many end at T with a posterior that rounds to printed[k] (|p - printed| < 0.005).
// REFUTED when some printed value is never attained, INCONCLUSIVE otherwise (one outcome of a
// random variable cannot confirm it). printed has one value per type.
ClaimResult check_x3_run(const Model& m, const Policy& p, const std::string& which, int horizon,
                         const std::vector<double>& printed, int samples);

}  // namespace apx::proofs

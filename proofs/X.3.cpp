// X.3 (Section VI, Fig. 2b-d): "with the min-entropy policy, the posterior of the true type at
// T = 9 is 0.94 (type 1), 0.96 (type 2), 1.00 (type 3); with the best of several random policies
// it is 0.93, 0.45, 0.81."
// The printed values come from one sampled trajectory each, so they are outcomes of a random
// variable. Check, for the min-entropy policy (the published final policy when ../shared/data
// is beside the repository, else apx's own trained policy):
//  - the certified expected posterior E[P(S0 = k | Y_{0:9}) | S0 = k] (bounds mode);
//  - 2000 sampled trajectories per type: how often the posterior at t = 9 rounds to the printed
//    value (posteriors in doubles along each trajectory: statistical).
// REFUTED if some printed value is never attained (then its probability is below 0.35% at 99.9%
// confidence); otherwise INCONCLUSIVE: one outcome of a random variable cannot be confirmed,
// and the random policies of the second half are not published, so it cannot be reproduced.
#include <cmath>
#include <filesystem>
#include <iomanip>
#include <sstream>

#include "apx/engine/bounds.hpp"
#include "apx/claims/claims.hpp"
#include "apx/sampling/sampler.hpp"
#include "X.hpp"

namespace apx::proofs {
namespace {

// P(S0 = type | y_{0:t}) along one trajectory, in doubles, at step t.
double posterior_at(const Model& m, const SampledPath& y, int type, int t) {
  const int N = m.n_states(), S = static_cast<int>(m.initial_support.size());
  std::vector<double> joint(S);
  for (int j = 0; j < S; ++j) {
    std::vector<double> alpha(N, 0.0), next(N);
    alpha[m.initial_support[j]] = m.initial[m.initial_support[j]].convert_to<double>();
    for (int s = 0; s <= t; ++s) {
      std::fill(next.begin(), next.end(), 0.0);
      for (int x = 0; x < N; ++x) {
        if (alpha[x] == 0) continue;
        const double v = alpha[x] * m.emission[x][y.actions[s]][y.observations[s]].convert_to<double>();
        if (s == t) {
          next[x] += v;
          continue;
        }
        for (int z = 0; z < N; ++z)
          if (m.transition[x][z] != 0) next[z] += v * m.transition[x][z].convert_to<double>();
      }
      alpha.swap(next);
    }
    for (double v : alpha) joint[j] += v;
  }
  double total = 0;
  for (double v : joint) total += v;
  return joint[type] / total;
}

}  // namespace

ClaimResult check_x3_run(const Model& m, const Policy& p, const std::string& which, int T,
                         const std::vector<double>& printed, int samples) {
  ClaimResult r;
  r.id = "X.3";
  r.statement = "posterior of the true type at T=9: 0.94, 0.96, 1.00 (min-entropy policy); 0.93, 0.45, 0.81 (best random)";
  r.arithmetic = "sampled";
  const int S = static_cast<int>(printed.size());
  if (static_cast<int>(m.initial_support.size()) != S) {
    r.evidence = "the model has " + std::to_string(m.initial_support.size()) + " types, the claim " + std::to_string(S);
    return r;
  }
  BoundsOptions bo;
  bo.horizon = T;
  bo.posterior = true;
  BoundsResult expected = bounds_policy_entropy(m, p, bo);
  Sampler sampler(m, p);
  std::ostringstream ev;
  ev.precision(4);
  ev << which << ": expected posterior at t=" << T << " (certified)";
  bool never = false;
  std::vector<int> hits(S, 0);
  for (int k = 0; k < S; ++k) {
    SamplerOptions so;
    so.horizon = T;
    so.samples = samples;
    so.seed = 31 + static_cast<std::uint64_t>(k);
    for (const SampledPath& y : sampler.paths(so, k))
      if (std::abs(posterior_at(m, y, k, T) - printed[k]) < 0.005) ++hits[k];
    never = never || hits[k] == 0;
    ev << (k ? ", " : " ") << std::fixed << std::setprecision(4) << expected.posterior_lower[T * S + k];
  }
  ev << "; single trajectories rounding to the printed value:";
  for (int k = 0; k < S; ++k) ev << (k ? ", " : " ") << hits[k];
  ev << " of " << samples << " (types 1-" << S << ")";
  r.cases = 1;
  r.comparisons = static_cast<std::uint64_t>(S) * samples;
  r.evidence = ev.str();
  if (never) {
    r.verdict = Verdict::Refuted;
    r.counterexample = {{"policy", which}, {"horizon", T}, {"samples_per_type", samples}, {"hits", hits}, {"printed", printed}};
  }
  return r;
}

namespace {
ClaimResult check_x3(const std::vector<CheckCase>&) {
  const std::string model_file = claims_models_dir() + "/gridworld.json";
  std::string policy_file = claims_models_dir() + "/../../shared/data/published-final-policy.json";
  std::string which = "the published final policy";
  if (!std::filesystem::exists(policy_file)) {
    policy_file = claims_models_dir() + "/gridworld-apx-trained.json";
    which = "apx's trained policy (the published one is not beside the repository)";
  }
  if (!std::filesystem::exists(model_file) || !std::filesystem::exists(policy_file)) {
    ClaimResult r;
    r.id = "X.3";
    r.arithmetic = "sampled";
    r.evidence = "no " + model_file + " or " + policy_file;
    return r;
  }
  Model m = load_model(model_file);
  ClaimResult r = check_x3_run(m, load_policy(policy_file, m), which, 9, {0.94, 0.96, 1.00}, 2000);
  r.evidence += "; the random half is not reproducible (its policies are not published)";
  if (r.verdict == Verdict::Refuted) r.counterexample["model"] = model_file, r.counterexample["policy"] = policy_file;
  return r;
}

const RegisterCustomClaim kX3(CustomClaim{"X.3", "the posteriors of Fig. 2b-d at T=9", check_x3});
}  // namespace
}  // namespace apx::proofs

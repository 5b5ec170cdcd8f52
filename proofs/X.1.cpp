// X.1 (Section VI): on the grid world with K = 2, T = 10, M = 2000, step 0.5 and 2000
// iterations, "the entropy converges to about 0.22".
// Check: apx runs the paper's algorithm with exactly those settings (apx::train_policy, seed 1,
// logits uniform in [0, 1)) on models/gridworld.json, then estimates the entropy of the
// final policy with 200,000 sampled trajectories (doubles; statistical). "About 0.22" is read
// as within 10%: [0.198, 0.242]. REFUTED when the 99.9% confidence interval lies outside it,
// HOLDS when inside, INCONCLUSIVE otherwise. (The README also gives the certified value of the
// published final policy at T = 10, 0.148344 bits, and the cross-check of the published log.)
// The evidence adds the same run on the variant whose priors follow the paper's text.
#include <filesystem>
#include <sstream>

#include "apx/claims.hpp"
#include "apx/gridworld.hpp"
#include "apx/optimizer.hpp"
#include "apx/sampler.hpp"

namespace apx::proofs {
namespace {
ClaimResult check_x1(const std::vector<CheckCase>&) {
  ClaimResult r;
  r.id = "X.1";
  r.statement = "grid world, K=2, T=10, M=2000, step 0.5, 2000 iterations: the entropy converges to about 0.22";
  r.arithmetic = "sampled";
  const std::string file = claims_models_dir() + "/gridworld.json";
  if (!std::filesystem::exists(file)) {
    r.evidence = "no " + file + " (apx gridworld writes it)";
    return r;
  }
  // The paper's algorithm with its settings, then H of the final policy from 200,000 trajectories.
  auto run = [](const Model& m, double& last_logged) {
    Policy structure = zero_logits_policy(m, 2);
    TrainOptions o;
    o.horizon = 10;
    o.samples = 2000;
    o.iterations = 2000;
    o.step = 0.5;
    o.seed = 1;
    std::vector<double> theta = initial_logits_uniform01(structure.n_params(), 1);
    last_logged = train_policy(m, structure, theta, o, {}).back().entropy;
    Sampler sampler(m, structure);
    sampler.set_logits(theta);
    SamplerOptions so;
    so.horizon = 10;
    so.samples = 200000;
    so.seed = 7;
    so.gradient = false;
    return sampler.estimate(so);
  };
  Model m = load_model(file);
  double last_logged = 0, variant_logged = 0;
  SampledEstimate e = run(m, last_logged);
  // Context, not the verdict: the priors paired as the paper's text pairs them (type 1 at (0,3)
  // with 0.1), the variant whose H the published run's log matches (README, the cross-check).
  GridWorldSpec text_priors;
  text_priors.starts = {{{3, 0}, Rational(2, 5)}, {{0, 3}, Rational(1, 10)}, {{5, 2}, Rational(1, 2)}};
  SampledEstimate ev_text = run(build_gridworld(text_priors).model, variant_logged);
  const double z = two_sided_normal_quantile(0.001), lo = e.entropy - z * e.entropy_se, hi = e.entropy + z * e.entropy_se;
  const double claim_lo = 0.22 * 0.9, claim_hi = 0.22 * 1.1;
  r.cases = 1;
  r.comparisons = 1;
  std::ostringstream ev;
  ev.precision(4);
  ev << "apx's run of the algorithm (seed 1) ends at H = " << e.entropy << " +- " << e.entropy_se
     << " bits (200000 sampled trajectories; 99.9% interval [" << lo << ", " << hi << "]; the run's last logged estimate "
     << last_logged << "), against 0.22 +- 10%; on the variant with the paper's text priors ((0,3) 0.1, (3,0) 0.4, "
     << "(5,2) 0.5) the same run ends at " << ev_text.entropy << " +- " << ev_text.entropy_se;
  r.evidence = ev.str();
  std::ostringstream dl, du;
  dl.precision(6);
  du.precision(6);
  dl << std::max(0.0, std::max(claim_lo - hi, lo - claim_hi));
  du << std::max(std::abs(0.22 - lo), std::abs(0.22 - hi));
  r.deviation_lower = dl.str();
  r.deviation_upper = du.str();
  if (hi < claim_lo || lo > claim_hi) {
    r.verdict = Verdict::Refuted;
    r.counterexample = {{"model", file},          {"memory", 2},
                        {"horizon", 10},          {"samples", 2000},
                        {"step", 0.5},            {"iterations", 2000},
                        {"seed", 1},              {"final_entropy_estimate", e.entropy},
                        {"standard_error", e.entropy_se}, {"claimed", 0.22}};
  } else if (lo >= claim_lo && hi <= claim_hi) {
    r.verdict = Verdict::Holds;
  }
  return r;
}

const RegisterCustomClaim kX1(CustomClaim{"X.1", "the grid-world run converges to about 0.22", check_x1});
}  // namespace
}  // namespace apx::proofs

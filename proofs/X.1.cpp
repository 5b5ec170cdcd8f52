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

#include "apx/claims/claims.hpp"
#include "apx/model/gridworld.hpp"
#include "apx/sampling/training.hpp"
#include "apx/sampling/sampler.hpp"
#include "X.hpp"

namespace apx::proofs {

ClaimResult check_x1_run(const Model& m, const std::string& label, const X1Run& x) {
  ClaimResult r;
  r.id = "X.1";
  r.statement = "grid world, K=2, T=10, M=2000, step 0.5, 2000 iterations: the entropy converges to about 0.22";
  r.arithmetic = "sampled";
  Policy structure = zero_logits_policy(m, x.memory);
  TrainOptions o;
  o.horizon = x.horizon;
  o.samples = x.samples;
  o.iterations = x.iterations;
  o.step = x.step;
  o.seed = x.seed;
  std::vector<double> theta = initial_logits_uniform01(structure.n_params(), x.seed);
  const double last_logged = train_policy(m, structure, theta, o, {}).back().entropy;
  Sampler sampler(m, structure);
  sampler.set_logits(theta);
  SamplerOptions so;
  so.horizon = x.horizon;
  so.samples = x.final_samples;
  so.seed = 7;
  so.gradient = false;
  const SampledEstimate e = sampler.estimate(so);
  const double z = two_sided_normal_quantile(0.001), lo = e.entropy - z * e.entropy_se, hi = e.entropy + z * e.entropy_se;
  const double claim_lo = x.claimed * 0.9, claim_hi = x.claimed * 1.1;
  r.cases = 1;
  r.comparisons = 1;
  std::ostringstream ev;
  ev.precision(4);
  ev << "apx's run of the algorithm (seed " << x.seed << ") ends at H = " << e.entropy << " +- " << e.entropy_se << " bits ("
     << x.final_samples << " sampled trajectories; 99.9% interval [" << lo << ", " << hi
     << "]; the run's last logged estimate " << last_logged << "), against " << x.claimed << " +- 10%";
  r.evidence = ev.str();
  std::ostringstream dl, du;
  dl.precision(6);
  du.precision(6);
  dl << std::max(0.0, std::max(claim_lo - hi, lo - claim_hi));
  du << std::max(std::abs(x.claimed - lo), std::abs(x.claimed - hi));
  r.deviation_lower = dl.str();
  r.deviation_upper = du.str();
  if (hi < claim_lo || lo > claim_hi) {
    r.verdict = Verdict::Refuted;
    r.counterexample = {{"model", label},       {"memory", x.memory},
                        {"horizon", x.horizon}, {"samples", x.samples},
                        {"step", x.step},       {"iterations", x.iterations},
                        {"seed", x.seed},       {"final_entropy_estimate", e.entropy},
                        {"standard_error", e.entropy_se}, {"claimed", x.claimed}};
  } else if (lo >= claim_lo && hi <= claim_hi) {
    r.verdict = Verdict::Holds;
  }
  return r;
}

namespace {
ClaimResult check_x1(const std::vector<CheckCase>&) {
  const std::string file = claims_models_dir() + "/gridworld.json";
  if (!std::filesystem::exists(file)) {
    ClaimResult r;
    r.id = "X.1";
    r.arithmetic = "sampled";
    r.evidence = "no " + file + " (apx gridworld writes it)";
    return r;
  }
  ClaimResult r = check_x1_run(load_model(file), file, X1Run{});
  // Context, not the verdict: the priors paired as the paper's text pairs them (type 1 at (0,3)
  // with 0.1), a variant whose H is near the published run's log (README, the cross-check:
  // its mean fits the log, its predicted spread does not).
  GridWorldSpec text_priors;
  text_priors.starts = {{{3, 0}, Rational(2, 5)}, {{0, 3}, Rational(1, 10)}, {{5, 2}, Rational(1, 2)}};
  const ClaimResult variant = check_x1_run(build_gridworld(text_priors).model, "text-priors variant", X1Run{});
  const std::string& v = variant.evidence;
  const auto at = v.find("ends at H = "), end = v.find(" bits", at);
  r.evidence += "; on the variant with the paper's text priors ((0,3) 0.1, (3,0) 0.4, (5,2) 0.5) the same run ends at " +
                v.substr(at + 12, end - at - 12);
  return r;
}

const RegisterCustomClaim kX1(CustomClaim{"X.1", "the grid-world run converges to about 0.22", check_x1});
}  // namespace
}  // namespace apx::proofs

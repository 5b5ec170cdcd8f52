// Statistical checks of the sampled estimator (claims E.1, E.2) against apx's exact values.
// For each case: many independent batches of M trajectories (apx::sample_estimate, distinct
// seeds). Unbiasedness: the mean over batches agrees with the exact value within a z-test at
// the 99.9% level, Bonferroni-corrected over every coordinate and case. Error scaling: the root
// mean square error over batches for M = 25, 100, 400, with the fitted exponent of M (1/sqrt(M)
// is -0.5). The numbers are doubles: a statistical verdict, not a certified one.
#pragma once
#include <cmath>
#include <sstream>

#include "apx/engine/engine.hpp"
#include "apx/common/hash.hpp"
#include "apx/sampling/sampler.hpp"
#include "expectations.hpp"

namespace apx::proofs {

constexpr int kBatches = 200;
// Below this, a root mean square error is the doubles' rounding, not sampling (the bias check's
// allowance for a zero-variance estimate).
constexpr double kRoundingLevel = 1e-12;


// The cases the statistical checks run on: the embedded models at T = 2, a few random ones.
inline std::vector<CheckCase> estimator_cases(const std::vector<CheckCase>& cases) {
  std::vector<CheckCase> out;
  for (const auto& c : cases)
    if (c.horizon == 2 && out.size() < 6) out.push_back(c);
  return out;
}

// values(case, M, seed) -> the estimates; exact(case) -> exact values (same length).
inline ClaimResult check_estimator(const std::string& id, const std::string& statement, const std::vector<CheckCase>& all,
                                   const std::function<std::vector<double>(const CheckCase&, int, std::uint64_t)>& values,
                                   const std::function<std::vector<double>(const CheckCase&)>& exact) {
  ClaimResult r;
  r.id = id;
  r.statement = statement;
  r.arithmetic = "sampled";
  auto cases = estimator_cases(all);
  std::vector<std::vector<double>> exacts;
  std::size_t tests = 0;
  for (const auto& c : cases) {
    exacts.push_back(exact(c));
    tests += exacts.back().size();
  }
  const double zcrit = two_sided_normal_quantile(0.001 / std::max<std::size_t>(1, tests));
  double worst_z = 0, worst_bias = 0, slope_min = 0, slope_max = -1e9;
  int no_variance = 0;  // cases whose estimate is exact at every M
  nlohmann::json failure;
  for (std::size_t ci = 0; ci < cases.size(); ++ci) {
    const auto& c = cases[ci];
    const auto& ex = exacts[ci];
    std::vector<double> log_m, log_rmse;
    for (int M : {25, 100, 400}) {
      std::vector<double> sum(ex.size(), 0), sum2(ex.size(), 0), sq(ex.size(), 0);
      for (int b = 0; b < kBatches; ++b) {
        auto v = values(c, M, hash::seed_step(static_cast<std::uint64_t>(b + 1), static_cast<std::uint64_t>(M)));
        for (std::size_t i = 0; i < ex.size(); ++i) {
          sum[i] += v[i];
          sum2[i] += v[i] * v[i];
          sq[i] += (v[i] - ex[i]) * (v[i] - ex[i]);
        }
      }
      double rmse = 0;
      for (std::size_t i = 0; i < ex.size(); ++i) {
        double mean = sum[i] / kBatches, var = (sum2[i] - kBatches * mean * mean) / (kBatches - 1);
        double se = std::sqrt(std::max(var, 0.0) / kBatches), bias = mean - ex[i];
        worst_bias = std::max(worst_bias, std::abs(bias));
        rmse += sq[i] / kBatches;
        if (se == 0) {
          if (std::abs(bias) > kRoundingLevel && failure.is_null())
            failure = {{"case", c.label}, {"samples", M}, {"index", i}, {"exact", ex[i]}, {"mean", mean}, {"se", 0}};
          continue;
        }
        double z = std::abs(bias) / se;
        if (z > worst_z) worst_z = z;
        if (z > zcrit && failure.is_null())
          failure = {{"case", c.label}, {"horizon", c.horizon}, {"samples", M}, {"index", i},
                     {"exact", ex[i]}, {"mean", mean}, {"se", se}, {"z", z}};
      }
      rmse = std::sqrt(rmse / std::max<std::size_t>(1, ex.size()));
      // An error at rounding level is no sampling error: the estimate has no variance on this case
      // (one observation: H(S0|Y=y) is the same for every y), and there is nothing to shrink.
      if (rmse > kRoundingLevel) {
        log_m.push_back(std::log(static_cast<double>(M)));
        log_rmse.push_back(std::log(rmse));
      }
      ++r.comparisons;
    }
    if (log_m.empty()) ++no_variance;
    if (log_m.size() >= 2) {  // least-squares slope of log rmse against log M
      double mx = 0, my = 0;
      for (std::size_t i = 0; i < log_m.size(); ++i) mx += log_m[i], my += log_rmse[i];
      mx /= log_m.size();
      my /= log_m.size();
      double num = 0, den = 0;
      for (std::size_t i = 0; i < log_m.size(); ++i) num += (log_m[i] - mx) * (log_rmse[i] - my), den += (log_m[i] - mx) * (log_m[i] - mx);
      double slope = num / den;
      slope_min = std::min(slope_min, slope);
      slope_max = std::max(slope_max, slope);
      if (std::abs(slope + 0.5) > 0.15 && failure.is_null())
        failure = {{"case", c.label}, {"horizon", c.horizon}, {"error_exponent", slope}};
    }
    ++r.cases;
  }
  std::ostringstream ev;
  ev.precision(3);
  ev << kBatches << " batches per M in {25,100,400} on " << r.cases << " cases: largest |z| " << worst_z
     << " (threshold " << zcrit << ", 99.9% Bonferroni over " << tests << "), largest |bias| " << worst_bias
     << ", error exponent of M in [" << slope_min << ", " << slope_max << "]"
     << (no_variance ? " (" + std::to_string(no_variance) + " with no sampling error: the estimate is exact)" : std::string())
     << " (sampled doubles)";
  r.evidence = ev.str();
  std::ostringstream dev;
  dev << worst_bias;
  r.deviation_lower = "0";
  r.deviation_upper = dev.str();
  if (r.cases == 0) {
    r.evidence = "no case applies";
  } else if (failure.is_null()) {
    r.verdict = Verdict::Holds;
  } else {
    r.verdict = Verdict::Refuted;
    r.counterexample = failure;
  }
  return r;
}

inline SamplerOptions sampler_options(const CheckCase& c, int M, std::uint64_t seed, bool gradient) {
  SamplerOptions o;
  o.horizon = c.horizon;
  o.samples = M;
  o.seed = seed;
  o.gradient = gradient;
  o.log2 = false;
  return o;
}

}  // namespace apx::proofs

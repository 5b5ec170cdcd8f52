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

// What the batches found so far: the largest |z| and |bias|, and the first failure.
struct EstimatorTally {
  double zcrit = 0;
  double worst_z = 0, worst_bias = 0;
  nlohmann::json failure;
};

// kBatches batches of M trajectories on case c: each coordinate's bias z-tested against ex (into
// t); returns the root mean square error over the batches.
inline double batches_at(const CheckCase& c, int M, const std::vector<double>& ex,
                         const std::function<std::vector<double>(const CheckCase&, int, std::uint64_t)>& values, EstimatorTally& t) {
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
    t.worst_bias = std::max(t.worst_bias, std::abs(bias));
    rmse += sq[i] / kBatches;
    if (se == 0) {
      if (std::abs(bias) > kRoundingLevel && t.failure.is_null())
        t.failure = {{"case", c.label}, {"samples", M}, {"index", i}, {"exact", ex[i]}, {"mean", mean}, {"se", 0}};
      continue;
    }
    double z = std::abs(bias) / se;
    if (z > t.worst_z) t.worst_z = z;
    if (z > t.zcrit && t.failure.is_null())
      t.failure = {{"case", c.label}, {"horizon", c.horizon}, {"samples", M}, {"index", i},
                   {"exact", ex[i]}, {"mean", mean}, {"se", se}, {"z", z}};
  }
  return std::sqrt(rmse / std::max<std::size_t>(1, ex.size()));
}

// The least-squares slope of y against x.
inline double least_squares_slope(const std::vector<double>& x, const std::vector<double>& y) {
  double mx = 0, my = 0;
  for (std::size_t i = 0; i < x.size(); ++i) mx += x[i], my += y[i];
  mx /= x.size();
  my /= x.size();
  double num = 0, den = 0;
  for (std::size_t i = 0; i < x.size(); ++i) num += (x[i] - mx) * (y[i] - my), den += (x[i] - mx) * (x[i] - mx);
  return num / den;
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
  EstimatorTally t;
  t.zcrit = two_sided_normal_quantile(0.001 / std::max<std::size_t>(1, tests));
  double slope_min = 0, slope_max = -1e9;
  int no_variance = 0;  // cases whose estimate is exact at every M
  for (std::size_t ci = 0; ci < cases.size(); ++ci) {
    const auto& c = cases[ci];
    std::vector<double> log_m, log_rmse;
    for (int M : {25, 100, 400}) {
      const double rmse = batches_at(c, M, exacts[ci], values, t);
      // An error at rounding level is no sampling error: the estimate has no variance on this case
      // (one observation: H(S0|Y=y) is the same for every y), and there is nothing to shrink.
      if (rmse > kRoundingLevel) {
        log_m.push_back(std::log(static_cast<double>(M)));
        log_rmse.push_back(std::log(rmse));
      }
      ++r.comparisons;
    }
    if (log_m.empty()) ++no_variance;
    if (log_m.size() >= 2) {  // the error's exponent of M: -0.5 for 1/sqrt(M)
      const double slope = least_squares_slope(log_m, log_rmse);
      slope_min = std::min(slope_min, slope);
      slope_max = std::max(slope_max, slope);
      if (std::abs(slope + 0.5) > 0.15 && t.failure.is_null())
        t.failure = {{"case", c.label}, {"horizon", c.horizon}, {"error_exponent", slope}};
    }
    ++r.cases;
  }
  std::ostringstream ev;
  ev.precision(3);
  ev << kBatches << " batches per M in {25,100,400} on " << r.cases << " cases: largest |z| " << t.worst_z
     << " (threshold " << t.zcrit << ", 99.9% Bonferroni over " << tests << "), largest |bias| " << t.worst_bias
     << ", error exponent of M in [" << slope_min << ", " << slope_max << "]"
     << (no_variance ? " (" + std::to_string(no_variance) + " with no sampling error: the estimate is exact)" : std::string())
     << " (sampled doubles)";
  r.evidence = ev.str();
  std::ostringstream dev;
  dev << t.worst_bias;
  r.deviation_lower = "0";
  r.deviation_upper = dev.str();
  if (r.cases == 0) {
    r.evidence = "no case applies";
  } else if (t.failure.is_null()) {
    r.verdict = Verdict::Holds;
  } else {
    r.verdict = Verdict::Refuted;
    r.counterexample = t.failure;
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

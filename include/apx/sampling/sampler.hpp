// The paper's sampled estimator (Section IV), in plain doubles (uncertified by nature):
//   H_hat      = (1/M) sum_k H(S0 | Y = y_k)
//   grad_hat H = -(1/M) sum_k sum_s0 P(s0|y_k) log P(s0|y_k) grad log P_theta(y_k)
// with y_k ~ M_theta i.i.d. Trajectory k draws from its own counter-based random stream
// (seed, k), so the result is identical for every thread count.
#pragma once
#include <cstdint>
#include <memory>
#include <vector>

#include "apx/model/model.hpp"
#include "apx/model/policy.hpp"

namespace apx {

struct SampledEstimate {
  int samples = 0;
  double entropy = 0, entropy_se = 0;             // mean and its standard error
  std::vector<double> gradient, gradient_se;      // index Policy::param_index(q, a)
};

struct SampledPath {
  std::vector<int> actions, observations;
};

struct SamplerOptions {
  int horizon = 0;
  int samples = 2000;
  std::uint64_t seed = 1;
  int threads = 1;
  bool log2 = true;
  bool gradient = true;
};

// The estimator with its tables built once (model in doubles, sparse transitions), so that a
// training loop only swaps the policy's probabilities between iterations.
class Sampler {
 public:
  // `structure` gives the memory (K, the memory transitions) and the initial probabilities.
  Sampler(const Model& m, const Policy& structure);
  ~Sampler();
  Sampler(const Sampler&) = delete;
  Sampler& operator=(const Sampler&) = delete;
  // pi(.|q) = softmax(theta[q * |A| ...]) in doubles.
  void set_logits(const std::vector<double>& theta);
  // Draw the trajectories from another model with the same observations and actions (a variant
  // whose hidden process differs); posteriors are still computed with the model. The types
  // (initial states) correspond by their order.
  void set_generator(const Model& generator);
  SampledEstimate estimate(const SamplerOptions& o) const;
  // o.samples trajectories (actions and observations) whose initial state is type `type`
  // (0-based index into S_0), each from the stream (o.seed, k).
  std::vector<struct SampledPath> paths(const SamplerOptions& o, int type) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

SampledEstimate sample_estimate(const Model& m, const Policy& p, const SamplerOptions& o);

// z with P(|Z| > z) = alpha for a standard normal Z (for tests on sampled estimates).
double two_sided_normal_quantile(double alpha);

}  // namespace apx

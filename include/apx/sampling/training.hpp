// The paper's policy-gradient algorithm (Section IV): gradient descent on H(S0 | Y) over the
// softmax logits of a finite-memory policy, with the sampled gradient estimate (or, beyond
// the paper, the gradient from enumerating every sequence: the engine in bounds mode, doubles,
// uncertified).
#pragma once
#include <cstdint>
#include <functional>
#include <nlohmann/json_fwd.hpp>
#include <string>
#include <vector>

#include "apx/model/model.hpp"
#include "apx/model/policy.hpp"

namespace apx {

enum class GradientSource { Sampled, Exact };

struct TrainOptions {
  int horizon = 10;
  int samples = 2000;       // M, per iteration (sampled gradient)
  int iterations = 2000;
  double step = 0.5;        // eta
  std::uint64_t seed = 1;
  int threads = 1;
  bool log2 = true;
  GradientSource gradient = GradientSource::Sampled;
  // The first iteration to run (a resumed run: theta is then theta_{first - 1}); iteration i's
  // samples depend only on the seed and i, so the rest of the run is the uninterrupted one.
  int first_iteration = 1;
};

// One iteration: the estimate of H and its gradient at theta_{i-1}, then the step to theta_i.
struct TrainRecord {
  int iteration = 0;
  double entropy = 0, entropy_se = 0;  // sampled: mean and standard error; exact: the engine's value, se 0
  double gradient_norm = 0;            // Euclidean norm of the gradient used
  double seconds = 0;                  // wall time of the iteration
};

// Runs `iterations` steps theta <- theta - step * grad from `theta` (|Q| * |A| logits, in place).
// Iteration i samples M trajectories from the seed's stream for i, so a run is reproducible and
// identical for every thread count. `on_iteration` sees each record as it is made.
std::vector<TrainRecord> train_policy(const Model& m, const Policy& structure, std::vector<double>& theta,
                                      const TrainOptions& o, const std::function<void(const TrainRecord&)>& on_iteration);

// Initial logits: uniform in [0, 1) from a seeded stream, or all zero.
std::vector<double> initial_logits_uniform01(int count, std::uint64_t seed);

// The policy with these logits, as an apx-policy/1 object whose values are the exact decimals
// of the doubles (the file means exactly the logits that were used).
nlohmann::json logits_policy_json(const Policy& structure, const Model& m, const std::vector<double>& theta,
                                  const std::string& description);
// The policy with these logits, each the exact rational value of its double.
Policy logits_policy(const Policy& structure, const std::vector<double>& theta);

}  // namespace apx

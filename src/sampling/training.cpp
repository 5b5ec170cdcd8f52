// Gradient descent on H(S0 | Y) over softmax logits: the paper's algorithm of Section IV.
#include "apx/sampling/training.hpp"
#include "apx/common/hash.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <nlohmann/json.hpp>

#include "apx/engine/engine.hpp"
#include "apx/sampling/sampler.hpp"

namespace apx {

std::vector<double> initial_logits_uniform01(int count, std::uint64_t seed) {
  std::vector<double> theta(count);
  hash::ChainedSplitMix64 stream{hash::splitmix64(seed ^ 0x5bd1e995u)};
  for (auto& x : theta) x = stream.uniform();
  return theta;
}

Policy logits_policy(const Policy& structure, const std::vector<double>& theta) {
  Policy p = structure;
  p.param = Parameterization::Logits;
  for (int q = 0; q < p.n_memory(); ++q)
    for (int a = 0; a < p.n_actions; ++a) p.values[q][a] = Rational(theta[p.param_index(q, a)]);
  return p;
}

nlohmann::json logits_policy_json(const Policy& structure, const Model& m, const std::vector<double>& theta,
                                  const std::string& description) {
  nlohmann::json j = policy_to_json(logits_policy(structure, theta), m);
  for (int q = 0; q < structure.n_memory(); ++q)
    for (int a = 0; a < structure.n_actions; ++a)
      j["rows"][q]["values"][m.actions[a]] = exact_decimal(theta[structure.param_index(q, a)]);
  j["description"] = description;
  return j;
}

std::vector<TrainRecord> train_policy(const Model& m, const Policy& structure, std::vector<double>& theta,
                                      const TrainOptions& o, const std::function<void(const TrainRecord&)>& on_iteration) {
  Sampler sampler(m, structure);
  SamplerOptions so;
  so.horizon = o.horizon;
  so.samples = o.samples;
  so.threads = o.threads;
  so.log2 = o.log2;
  so.gradient = true;
  std::vector<TrainRecord> log;
  for (int i = std::max(1, o.first_iteration); i <= o.iterations; ++i) {
    throw_if_interrupted();
    auto t0 = std::chrono::steady_clock::now();
    TrainRecord r;
    r.iteration = i;
    std::vector<double> grad;
    if (o.gradient == GradientSource::Sampled) {
      sampler.set_logits(theta);
      so.seed = hash::iteration_seed(o.seed, static_cast<std::uint64_t>(i));
      SampledEstimate e = sampler.estimate(so);
      r.entropy = e.entropy;
      r.entropy_se = e.entropy_se;
      grad = std::move(e.gradient);
    } else {
      EngineOptions eo;
      eo.horizon = o.horizon;
      eo.arithmetic = Arithmetic::Double;
      eo.mode = Mode::Bounds;  // one pass in doubles: H and the gradient through the score identity
      eo.threads = o.threads;
      eo.max_work = 5e7;
      eo.log2 = o.log2;
      EngineResult e = evaluate(m, logits_policy(structure, theta), eo);
      r.entropy = 0.5 * (e.entropy.lo + e.entropy.hi);
      for (const auto& g : e.gradient) grad.push_back(0.5 * (g.lo + g.hi));
    }
    double norm = 0;
    for (std::size_t k = 0; k < theta.size(); ++k) {
      theta[k] -= o.step * grad[k];
      norm += grad[k] * grad[k];
    }
    r.gradient_norm = std::sqrt(norm);
    r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    log.push_back(r);
    if (on_iteration) on_iteration(r);
  }
  return log;
}

}  // namespace apx

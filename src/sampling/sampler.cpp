// The sampled estimator: trajectories drawn one at a time (sampling/trajectories.hpp), sorted,
// and filtered once per distinct prefix (sampling/posterior_filter.hpp); tables built once per
// Sampler, so a training loop only swaps the policy's probabilities.
#include "apx/sampling/sampler.hpp"

#include <algorithm>
#include <cmath>
#include <functional>

#include "apx/common/error.hpp"
#include "apx/runtime/tasks.hpp"
#include "posterior_filter.hpp"
#include "trajectories.hpp"

namespace apx {

// The estimator: draw (trajectories.hpp), sort, filter (posterior_filter.hpp), sum.
struct Sampler::Impl {
  sampling::PosteriorFilter filter;
  sampling::TrajectorySource source;

  Impl(const Model& m, const Policy& p) : filter(m), source(m, p) {}

  // Work in fixed chunks (their number does not depend on the threads), on the one task runner
  // (runtime/tasks.hpp): results are identical for every thread count.
  static constexpr int kChunks = 16;
  static void in_chunks(int threads, const std::function<void(int)>& fn) {
    run_tasks(threads, kChunks, [&](std::size_t c) { fn(static_cast<int>(c)); });
  }
  static std::pair<std::size_t, std::size_t> chunk(int M, int c) {
    return {static_cast<std::size_t>(M) * c / kChunks, static_cast<std::size_t>(M) * (c + 1) / kChunks};
  }

  // The trajectories' indices sorted by code sequence (ties by index: a total order), so equal
  // prefixes are adjacent.
  std::vector<int> sorted_order(const std::vector<std::uint16_t>& codes, int M, std::size_t len) const {
    std::vector<int> order(M);
    for (int k = 0; k < M; ++k) order[k] = k;
    int bits = 1;
    while ((1 << bits) < source.nA * source.nO) ++bits;
    if (static_cast<std::size_t>(bits) * len <= 64) {
      // The whole sequence packed into one key, first code in the high bits: the same order.
      std::vector<std::pair<std::uint64_t, int>> keyed(M);
      for (int k = 0; k < M; ++k) {
        std::uint64_t key = 0;
        for (std::size_t t = 0; t < len; ++t) key = (key << bits) | codes[k * len + t];
        keyed[k] = {key, k};
      }
      std::sort(keyed.begin(), keyed.end());
      for (int k = 0; k < M; ++k) order[k] = keyed[k].second;
    } else {
      std::sort(order.begin(), order.end(), [&](int x, int y) {
        const std::uint16_t *a = &codes[x * len], *b = &codes[y * len];
        for (std::size_t t = 0; t < len; ++t)
          if (a[t] != b[t]) return a[t] < b[t];
        return x < y;
      });
    }
    return order;
  }

  SampledEstimate estimate(const SamplerOptions& o) const {
    const int M = o.samples, T = o.horizon;
    const double log_scale = o.log2 ? 1.0 / std::log(2.0) : 1.0;
    const std::size_t len = static_cast<std::size_t>(T) + 1;
    std::vector<std::uint16_t> codes(static_cast<std::size_t>(M) * len);
    std::vector<int> visits(codes.size());
    std::vector<double> h(M);
    in_chunks(o.threads, [&](int c) {
      auto [b, e] = chunk(M, c);
      for (std::size_t k = b; k < e; ++k) {
        sampling::Stream rng(o.seed, static_cast<std::uint64_t>(k));
        source.sample_path(rng, T, &codes[k * len], &visits[k * len]);
      }
    });
    const std::vector<int> order = sorted_order(codes, M, len);
    in_chunks(o.threads, [&](int c) {
      auto [b, e] = chunk(M, c);
      filter.entropies(order, b, e, codes.data(), T, log_scale, h);
    });
    return sums(h, visits, len, o.gradient);
  }

  // The estimates, summed in trajectory order: the mean of h(y_k), and of h(y_k) times the
  // score grad log P_theta(y_k) = sum_t (e_{a_t} - pi(.|q_t)) in row q_t, with standard errors.
  SampledEstimate sums(const std::vector<double>& h, const std::vector<int>& visits, std::size_t len, bool gradient) const {
    const int nA = source.nA, nQ = source.nQ, D = nQ * nA, M = static_cast<int>(h.size());
    const std::vector<double>& pi = source.pi;
    SampledEstimate est;
    est.samples = M;
    double hs = 0, h2 = 0;
    std::vector<double> g(gradient ? D : 0, 0.0), g2(g.size(), 0.0), score(g.size(), 0.0);
    std::vector<int> rows, row_seen(gradient ? nQ : 0, -1);
    for (int k = 0; k < M; ++k) {
      hs += h[k];
      h2 += h[k] * h[k];
      if (!gradient) continue;
      rows.clear();
      for (std::size_t t = 0; t < len; ++t) {
        const int v = visits[k * len + t], qq = v / nA;
        if (row_seen[qq] != k) row_seen[qq] = k, rows.push_back(qq);
        for (int c = 0; c < nA; ++c) score[qq * nA + c] -= pi[qq * nA + c];
        score[v] += 1.0;
      }
      for (int qq : rows)
        for (int c = 0; c < nA; ++c) {
          double& sc = score[qq * nA + c];
          const double x = h[k] * sc;
          g[qq * nA + c] += x;
          g2[qq * nA + c] += x * x;
          sc = 0;
        }
    }
    auto se = [M](double sum, double sum2) {
      double mean = sum / M, var = M > 1 ? std::max(0.0, (sum2 - M * mean * mean) / (M - 1)) : 0.0;
      return std::sqrt(var / M);
    };
    est.entropy = hs / M;
    est.entropy_se = se(hs, h2);
    for (std::size_t i = 0; i < g.size(); ++i) {
      est.gradient.push_back(g[i] / M);
      est.gradient_se.push_back(se(g[i], g2[i]));
    }
    return est;
  }
};

Sampler::Sampler(const Model& m, const Policy& structure) : impl_(std::make_unique<Impl>(m, structure)) {}
Sampler::~Sampler() = default;
void Sampler::set_logits(const std::vector<double>& theta) { impl_->source.set_logits(theta); }
void Sampler::set_generator(const Model& g) {
  const sampling::PosteriorFilter& f = impl_->filter;
  if (g.n_obs() != f.nO || g.n_actions() != f.nA || g.observations != f.observations || g.actions != f.actions)
    throw InputError(g.file, "", "the generating model must have the same observations and actions as the model",
                     "give a variant of the same model");
  if (g.initial_support.size() != f.support.size())
    throw InputError(g.file, "/initial",
                     "has " + std::to_string(g.initial_support.size()) + " initial states, the model " +
                         std::to_string(f.support.size()) + " (the types correspond by their order)",
                     "give a variant of the same model");
  impl_->source.build_generator(g);
}
SampledEstimate Sampler::estimate(const SamplerOptions& o) const { return impl_->estimate(o); }
std::vector<SampledPath> Sampler::paths(const SamplerOptions& o, int type) const {
  const Impl& I = *impl_;
  if (type < 0 || type >= static_cast<int>(I.filter.support.size()))
    throw InputError("", "{type}", "there is no type " + std::to_string(type + 1), "give 1 .. |S0|");
  const int start = I.source.gen.N == I.filter.N ? I.filter.support[type] : type;  // a generator lists the types first
  std::vector<SampledPath> out(o.samples);
  std::vector<std::uint16_t> codes(o.horizon + 1);
  std::vector<int> visits(o.horizon + 1);
  for (int k = 0; k < o.samples; ++k) {
    sampling::Stream rng(o.seed, static_cast<std::uint64_t>(k));
    I.source.sample_path(rng, o.horizon, codes.data(), visits.data(), start);
    for (int c : codes) {
      out[k].actions.push_back(c / I.filter.nO);
      out[k].observations.push_back(c % I.filter.nO);
    }
  }
  return out;
}

SampledEstimate sample_estimate(const Model& m, const Policy& p, const SamplerOptions& o) {
  return Sampler(m, p).estimate(o);
}

double two_sided_normal_quantile(double alpha) {
  double lo = 0, hi = 40;  // bisection on erfc(z / sqrt 2) = alpha
  for (int i = 0; i < 200; ++i) {
    double mid = 0.5 * (lo + hi);
    (std::erfc(mid / std::sqrt(2.0)) > alpha ? lo : hi) = mid;
  }
  return hi;
}

}  // namespace apx

#include "apx/sampler.hpp"

#include <algorithm>
#include <cmath>
#include <thread>

namespace apx {

namespace {
// SplitMix64: a counter-based stream per (seed, trajectory).
struct Stream {
  std::uint64_t state;
  Stream(std::uint64_t seed, std::uint64_t k) : state(seed * 0x9e3779b97f4a7c15ull ^ (k + 0x632be59bd9b4e019ull)) { next(); }
  std::uint64_t next() {
    std::uint64_t z = (state += 0x9e3779b97f4a7c15ull);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
    return z ^ (z >> 31);
  }
  double uniform() { return static_cast<double>(next() >> 11) * 0x1.0p-53; }
};

int draw(const std::vector<double>& cdf, double u) {
  auto it = std::upper_bound(cdf.begin(), cdf.end(), u);
  return static_cast<int>(std::min<std::ptrdiff_t>(it - cdf.begin(), static_cast<std::ptrdiff_t>(cdf.size()) - 1));
}
std::vector<double> cdf_of(const std::vector<double>& p) {
  std::vector<double> c(p.size());
  double s = 0;
  for (std::size_t i = 0; i < p.size(); ++i) c[i] = (s += p[i]);
  return c;
}

struct Tables {
  int N, nO, nA, S;
  std::vector<double> mu;                             // initial
  std::vector<std::vector<double>> trans_cdf;         // [s]
  std::vector<std::vector<double>> emit_cdf;          // [s*nA+a]
  std::vector<std::vector<std::pair<int, double>>> trans;  // [s] sparse P(s'|s)
  std::vector<double> emit;                           // [(s*nA+a)*nO+o]
  std::vector<std::vector<double>> pi, pi_cdf;        // [q]
  explicit Tables(const Model& m, const Policy& p)
      : N(m.n_states()), nO(m.n_obs()), nA(m.n_actions()), S(static_cast<int>(m.initial_support.size())) {
    for (const auto& x : m.initial) mu.push_back(x.convert_to<double>());
    for (int s = 0; s < N; ++s) {
      std::vector<double> row;
      trans.emplace_back();
      for (int t = 0; t < N; ++t) {
        row.push_back(m.transition[s][t].convert_to<double>());
        if (m.transition[s][t] != 0) trans.back().emplace_back(t, row.back());
      }
      trans_cdf.push_back(cdf_of(row));
      for (int a = 0; a < nA; ++a) {
        std::vector<double> e;
        for (int o = 0; o < nO; ++o) e.push_back(m.emission[s][a][o].convert_to<double>());
        emit_cdf.push_back(cdf_of(e));
        emit.insert(emit.end(), e.begin(), e.end());
      }
    }
    for (int q = 0; q < p.n_memory(); ++q) {
      std::vector<double> row(nA);
      if (p.param == Parameterization::Logits) {
        double mx = -1e300, sum = 0;
        for (int a = 0; a < nA; ++a) mx = std::max(mx, p.values[q][a].convert_to<double>());
        for (int a = 0; a < nA; ++a) sum += row[a] = std::exp(p.values[q][a].convert_to<double>() - mx);
        for (auto& x : row) x /= sum;
      } else {
        for (int a = 0; a < nA; ++a) row[a] = p.values[q][a].convert_to<double>();
      }
      pi.push_back(row);
      pi_cdf.push_back(cdf_of(row));
    }
  }
};

struct Partial {
  double h = 0, h2 = 0;
  std::vector<double> g, g2;
};
}  // namespace

SampledEstimate sample_estimate(const Model& m, const Policy& p, const SamplerOptions& o) {
  const Tables tb(m, p);
  const int D = p.n_params(), M = o.samples, T = o.horizon;
  std::vector<double> initial_cdf = cdf_of(tb.mu);
  const double log_scale = o.log2 ? 1.0 / std::log(2.0) : 1.0;
  // Fixed blocks of trajectories, summed in block order: identical for every thread count.
  constexpr int kBlock = 256;
  const int blocks = (M + kBlock - 1) / kBlock;
  std::vector<Partial> parts(blocks);
  auto run_block = [&](int b) {
    Partial& part = parts[b];
    part.g.assign(o.gradient ? D : 0, 0.0);
    part.g2.assign(o.gradient ? D : 0, 0.0);
    std::vector<double> alpha(static_cast<std::size_t>(tb.S) * tb.N), next(alpha.size()), score(o.gradient ? D : 0);
    std::vector<int> touched;
    for (int k = b * kBlock; k < std::min(M, (b + 1) * kBlock); ++k) {
      Stream rng(o.seed, static_cast<std::uint64_t>(k));
      int s = draw(initial_cdf, rng.uniform()), q = 0;
      std::fill(alpha.begin(), alpha.end(), 0.0);
      for (int j = 0; j < tb.S; ++j) alpha[j * tb.N + m.initial_support[j]] = tb.mu[m.initial_support[j]];
      touched.clear();
      for (int t = 0; t <= T; ++t) {
        int a = draw(tb.pi_cdf[q], rng.uniform());
        int obs = draw(tb.emit_cdf[s * tb.nA + a], rng.uniform());
        if (o.gradient) {  // grad log pi(a | q) = e_a - pi(.|q) in row q
          for (int c = 0; c < tb.nA; ++c) score[q * tb.nA + c] += (c == a ? 1.0 : 0.0) - tb.pi[q][c];
          touched.push_back(q);
        }
        // filter: alpha <- emission, then transition (normalised to avoid underflow)
        double total = 0;
        std::fill(next.begin(), next.end(), 0.0);
        for (int j = 0; j < tb.S; ++j)
          for (int x = 0; x < tb.N; ++x) {
            double v = alpha[j * tb.N + x];
            if (v == 0) continue;
            v *= tb.emit[(x * tb.nA + a) * tb.nO + obs];
            if (v == 0) continue;
            if (t == T) {
              next[j * tb.N + x] = v;
            } else {
              for (const auto& [y, pr] : tb.trans[x]) next[j * tb.N + y] += v * pr;
            }
            total += v;
          }
        for (auto& v : next) v /= total;
        alpha.swap(next);
        if (t < T) {
          s = draw(tb.trans_cdf[s], rng.uniform());
          q = p.next[q][obs];
        }
      }
      double h = 0;
      for (int j = 0; j < tb.S; ++j) {
        double post = 0;
        for (int x = 0; x < tb.N; ++x) post += alpha[j * tb.N + x];
        if (post > 0) h -= post * std::log(post) * log_scale;
      }
      part.h += h;
      part.h2 += h * h;
      if (o.gradient) {
        std::sort(touched.begin(), touched.end());
        touched.erase(std::unique(touched.begin(), touched.end()), touched.end());
        for (int qq : touched)
          for (int c = 0; c < tb.nA; ++c) {
            double& sc = score[qq * tb.nA + c];
            part.g[qq * tb.nA + c] += h * sc;
            part.g2[qq * tb.nA + c] += h * sc * h * sc;
            sc = 0;
          }
      }
    }
  };
  int threads = std::max(1, std::min(o.threads, blocks));
  std::vector<std::thread> pool;
  for (int t = 0; t < threads; ++t)
    pool.emplace_back([&, t] {
      for (int b = t; b < blocks; b += threads) run_block(b);
    });
  for (auto& th : pool) th.join();
  SampledEstimate e;
  e.samples = M;
  double h = 0, h2 = 0;
  std::vector<double> g(o.gradient ? D : 0, 0.0), g2(g.size(), 0.0);
  for (const auto& part : parts) {
    h += part.h;
    h2 += part.h2;
    for (std::size_t i = 0; i < g.size(); ++i) g[i] += part.g[i], g2[i] += part.g2[i];
  }
  auto se = [M](double sum, double sum2) {
    double mean = sum / M, var = M > 1 ? std::max(0.0, (sum2 - M * mean * mean) / (M - 1)) : 0.0;
    return std::sqrt(var / M);
  };
  e.entropy = h / M;
  e.entropy_se = se(h, h2);
  for (std::size_t i = 0; i < g.size(); ++i) {
    e.gradient.push_back(g[i] / M);
    e.gradient_se.push_back(se(g[i], g2[i]));
  }
  return e;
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

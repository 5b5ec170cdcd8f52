// The sampled estimator: one trajectory at a time, the filter over (s0, s) kept sparse (the
// support of each initial state's forward vector is small), tables built once per Sampler.
#include "apx/sampler.hpp"

#include <algorithm>
#include <cmath>
#include <functional>

#include "apx/error.hpp"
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

// The first index whose cumulative probability exceeds u (the last one when rounding leaves
// the total just below u).
inline int draw(const double* cdf, int n, double u) {
  for (int i = 0; i < n - 1; ++i)
    if (u < cdf[i]) return i;
  return n - 1;
}

}  // namespace

struct Sampler::Impl {
  int N, nO, nA, S, nQ;
  std::vector<std::string> observations, actions;
  std::vector<int> support;                          // S_0
  // the filter's tables (sampling draws from `gen`, built from this model or another one)
  std::vector<double> mu;                            // over states
  std::vector<int> trans_begin;                      // CSR rows of P(s'|s)
  std::vector<int> trans_to;
  std::vector<double> trans_p;
  std::vector<double> emit;                          // [(s*nA+a)*nO+o]
  std::vector<int> next;                             // [q*nO+o]
  std::vector<double> pi, pi_cdf;                    // [q*nA+a]

  Impl(const Model& m, const Policy& p)
      : N(m.n_states()), nO(m.n_obs()), nA(m.n_actions()), S(static_cast<int>(m.initial_support.size())),
        nQ(p.n_memory()), observations(m.observations), actions(m.actions), support(m.initial_support) {
    for (const auto& x : m.initial) mu.push_back(x.convert_to<double>());
    trans_begin.push_back(0);
    for (int s = 0; s < N; ++s) {
      for (int t = 0; t < N; ++t)
        if (m.transition[s][t] != 0) {
          trans_to.push_back(t);
          trans_p.push_back(m.transition[s][t].convert_to<double>());
        }
      trans_begin.push_back(static_cast<int>(trans_to.size()));
      for (int a = 0; a < nA; ++a)
        for (int o = 0; o < nO; ++o) emit.push_back(m.emission[s][a][o].convert_to<double>());
    }
    for (int q = 0; q < nQ; ++q)
      for (int o = 0; o < nO; ++o) next.push_back(p.next[q][o]);
    build_generator(m);
    if (N <= 64)
      for (int x = 0; x < N; ++x) {
        std::uint64_t r = 0;
        for (int e = trans_begin[x]; e < trans_begin[x + 1]; ++e) r |= 1ull << trans_to[e];
        reach.push_back(r);
      }
    pi.assign(static_cast<std::size_t>(nQ) * nA, 0.0);
    if (p.param == Parameterization::Logits) {
      std::vector<double> theta;
      for (const auto& row : p.values)
        for (const auto& x : row) theta.push_back(x.convert_to<double>());
      set_logits(theta);
    } else {
      for (int q = 0; q < nQ; ++q)
        for (int a = 0; a < nA; ++a) pi[q * nA + a] = p.values[q][a].convert_to<double>();
      build_pi_cdf();
    }
  }

  void build_pi_cdf() {
    pi_cdf.resize(pi.size());
    for (int q = 0; q < nQ; ++q) {
      double c = 0;
      for (int a = 0; a < nA; ++a) pi_cdf[q * nA + a] = c += pi[q * nA + a];
    }
  }

  void set_logits(const std::vector<double>& theta) {
    for (int q = 0; q < nQ; ++q) {
      double mx = -INFINITY, sum = 0;
      for (int a = 0; a < nA; ++a) mx = std::max(mx, theta[q * nA + a]);
      for (int a = 0; a < nA; ++a) sum += pi[q * nA + a] = std::exp(theta[q * nA + a] - mx);
      for (int a = 0; a < nA; ++a) pi[q * nA + a] /= sum;
    }
    build_pi_cdf();
  }

  int lanes() const { return S <= 1 ? 1 : S <= 2 ? 2 : S <= 4 ? 4 : S <= 8 ? 8 : S; }

  // A sampled trajectory: its queries and observations (code a * |O| + o per step) and the
  // (q, a) it visited. The hidden states are drawn too but only the codes matter afterwards.
  // The process that generates the trajectories: this model, or another one (set_generator).
  struct Generator {
    int N = 0;
    std::vector<double> initial_cdf, trans_cdf, emit_cdf;
    std::vector<int> trans_begin, trans_to;
  };
  Generator gen;
  void build_generator(const Model& g) {
    gen = Generator();
    gen.N = g.n_states();
    double c = 0;
    for (const auto& x : g.initial) gen.initial_cdf.push_back(c += x.convert_to<double>());
    gen.trans_begin.push_back(0);
    for (int s = 0; s < gen.N; ++s) {
      double cum = 0;
      for (int t = 0; t < gen.N; ++t)
        if (g.transition[s][t] != 0) {
          gen.trans_to.push_back(t);
          gen.trans_cdf.push_back(cum += g.transition[s][t].convert_to<double>());
        }
      gen.trans_begin.push_back(static_cast<int>(gen.trans_to.size()));
      for (int a = 0; a < nA; ++a) {
        double ce = 0;
        for (int o = 0; o < nO; ++o) gen.emit_cdf.push_back(ce += g.emission[s][a][o].convert_to<double>());
      }
    }
  }

  void sample_path(Stream& rng, int T, std::uint16_t* codes, int* visits, int start = -1) const {
    const Generator& G = gen;
    int s = draw(G.initial_cdf.data(), G.N, rng.uniform()), q = 0;
    if (start >= 0) s = start;  // conditioned on the initial state (the draw keeps the stream aligned)
    for (int t = 0; t <= T; ++t) {
      const int a = draw(&pi_cdf[q * nA], nA, rng.uniform());
      const int obs = draw(&G.emit_cdf[(s * nA + a) * nO], nO, rng.uniform());
      codes[t] = static_cast<std::uint16_t>(a * nO + obs);
      visits[t] = q * nA + a;
      if (t < T) {
        const int b = G.trans_begin[s];
        s = G.trans_to[b + draw(&G.trans_cdf[b], G.trans_begin[s + 1] - b, rng.uniform())];
        q = next[q * nO + obs];
      }
    }
  }

  // The forward vectors of every initial state side by side, [x * L + j], over the union of
  // their supports; normalised to sum 1 after each step (against underflow).
  struct Level {
    std::vector<double> alpha;
    std::vector<int> sup;
    double scale = 1;  // alpha * scale sums to 1 (applied lazily by the next step)
  };
  struct Scratch {
    std::vector<Level> level;  // [t]: the vector after steps 0..t-1
    std::vector<char> marked;
    std::vector<double> lane, post;
  };
  std::vector<std::uint64_t> reach;  // [x]: bit mask of P(.|x)'s support (N <= 64)

  // level t -> level t + 1 for the code (a, o); `last` keeps the emission only.
  template <int W>
  void step(const Level& from, int code, bool last, Level& to, Scratch& w) const {
    const int L = W ? W : S, a = code / nO, obs = code % nO;
    const bool small = N <= 64;
    std::uint64_t mask = 0;
    to.sup.clear();
    double total = 0;
    for (int x : from.sup) {
      const double e = emit[(x * nA + a) * nO + obs] * from.scale;
      if (e == 0) continue;
      const double* al = &from.alpha[x * L];
      double local[W ? W : 1];
      double* v = W ? local : w.lane.data();
      double sum = 0;
      for (int l = 0; l < L; ++l) sum += v[l] = al[l] * e;
      if (sum == 0) continue;
      total += sum;
      if (last) {
        double* fr = &to.alpha[x * L];
        for (int l = 0; l < L; ++l) fr[l] += v[l];
        if (!w.marked[x]) w.marked[x] = 1, to.sup.push_back(x);
        continue;
      }
      const int e0 = trans_begin[x], e1 = trans_begin[x + 1];
      for (int e2 = e0; e2 < e1; ++e2) {
        const double p = trans_p[e2];
        double* fr = &to.alpha[trans_to[e2] * L];
        for (int l = 0; l < L; ++l) fr[l] += v[l] * p;
      }
      if (small) {
        mask |= reach[x];
      } else {
        for (int e2 = e0; e2 < e1; ++e2)
          if (!w.marked[trans_to[e2]]) w.marked[trans_to[e2]] = 1, to.sup.push_back(trans_to[e2]);
      }
    }
    if (small && !last)
      for (; mask; mask &= mask - 1) to.sup.push_back(__builtin_ctzll(mask));
    else
      for (int x : to.sup) w.marked[x] = 0;
    to.scale = 1.0 / total;
  }
  template <int W>
  void clear(Level& lv) const {
    const int L = W ? W : S;
    for (int x : lv.sup)
      for (int l = 0; l < L; ++l) lv.alpha[x * L + l] = 0;
    lv.sup.clear();
  }

  // H(S0 | Y = y) of trajectories order[first..last) (sorted by their codes): the filter runs
  // once per distinct prefix, as a depth-first walk of the prefix tree.
  template <int W>
  void entropies(const std::vector<int>& order, std::size_t first, std::size_t last, const std::uint16_t* codes, int T,
                 double log_scale, std::vector<double>& h) const {
    const int L = W ? W : S;
    Scratch w;
    w.level.resize(T + 2);
    for (auto& lv : w.level) lv.alpha.assign(static_cast<std::size_t>(L) * N, 0.0);
    w.marked.assign(N, 0);
    w.lane.assign(L, 0.0);
    w.post.assign(L, 0.0);
    for (int j = 0; j < S; ++j) {
      w.level[0].alpha[support[j] * L + j] = mu[support[j]];
      w.level[0].sup.push_back(support[j]);
    }
    const std::uint16_t* prev = nullptr;
    for (std::size_t i = first; i < last; ++i) {
      const std::uint16_t* c = codes + static_cast<std::size_t>(order[i]) * (T + 1);
      int common = 0;  // levels 0..common are valid
      if (prev)
        while (common <= T && c[common] == prev[common]) ++common;
      if (prev && common == T + 1) {  // the same sequence: the same posterior
        h[order[i]] = h[order[i - 1]];
        continue;
      }
      for (int t = common; t <= T; ++t) {
        clear<W>(w.level[t + 1]);
        step<W>(w.level[t], c[t], t == T, w.level[t + 1], w);
      }
      std::fill(w.post.begin(), w.post.end(), 0.0);
      const double scale = w.level[T + 1].scale;
      for (int x : w.level[T + 1].sup)
        for (int l = 0; l < L; ++l) w.post[l] += w.level[T + 1].alpha[x * L + l];
      double hy = 0;
      for (int j = 0; j < S; ++j) {
        const double pj = w.post[j] * scale;
        if (pj > 0) hy -= pj * std::log(pj) * log_scale;
      }
      h[order[i]] = hy;
      prev = c;
    }
  }

  SampledEstimate estimate(const SamplerOptions& o) const {
    const int D = nQ * nA, M = o.samples, T = o.horizon;
    const double log_scale = o.log2 ? 1.0 / std::log(2.0) : 1.0;
    const std::size_t len = static_cast<std::size_t>(T) + 1;
    std::vector<std::uint16_t> codes(static_cast<std::size_t>(M) * len);
    std::vector<int> visits(codes.size());
    std::vector<double> h(M);
    // Work in fixed chunks (their number does not depend on the threads): results are identical
    // for every thread count.
    constexpr int kChunks = 16;
    const int threads = std::max(1, std::min(o.threads, kChunks));
    auto parallel = [&](const std::function<void(int)>& fn) {
      if (threads == 1) {
        for (int c = 0; c < kChunks; ++c) fn(c);
        return;
      }
      std::vector<std::thread> pool;
      for (int t = 0; t < threads; ++t)
        pool.emplace_back([&, t] {
          for (int c = t; c < kChunks; c += threads) fn(c);
        });
      for (auto& th : pool) th.join();
    };
    auto range = [M](int c) { return std::make_pair(static_cast<std::size_t>(M) * c / kChunks, static_cast<std::size_t>(M) * (c + 1) / kChunks); };
    parallel([&](int c) {
      auto [b, e] = range(c);
      for (std::size_t k = b; k < e; ++k) {
        Stream rng(o.seed, static_cast<std::uint64_t>(k));
        sample_path(rng, T, &codes[k * len], &visits[k * len]);
      }
    });
    // Sorted by code sequence (ties by index: a total order), so equal prefixes are adjacent.
    std::vector<int> order(M);
    for (int k = 0; k < M; ++k) order[k] = k;
    std::sort(order.begin(), order.end(), [&](int x, int y) {
      const std::uint16_t *a = &codes[x * len], *b = &codes[y * len];
      for (std::size_t t = 0; t < len; ++t)
        if (a[t] != b[t]) return a[t] < b[t];
      return x < y;
    });
    parallel([&](int c) {
      auto [b, e] = range(c);
      switch (lanes()) {
        case 1: entropies<1>(order, b, e, codes.data(), T, log_scale, h); break;
        case 2: entropies<2>(order, b, e, codes.data(), T, log_scale, h); break;
        case 4: entropies<4>(order, b, e, codes.data(), T, log_scale, h); break;
        case 8: entropies<8>(order, b, e, codes.data(), T, log_scale, h); break;
        default: entropies<0>(order, b, e, codes.data(), T, log_scale, h); break;
      }
    });
    // Sums in trajectory order.
    SampledEstimate est;
    est.samples = M;
    double hs = 0, h2 = 0;
    std::vector<double> g(o.gradient ? D : 0, 0.0), g2(g.size(), 0.0), score(g.size(), 0.0);
    std::vector<int> rows;
    for (int k = 0; k < M; ++k) {
      hs += h[k];
      h2 += h[k] * h[k];
      if (!o.gradient) continue;
      // grad log P_theta(y) = sum_t (e_{a_t} - pi(.|q_t)) in row q_t
      rows.clear();
      for (std::size_t t = 0; t < len; ++t) {
        const int v = visits[k * len + t], qq = v / nA;
        if (std::find(rows.begin(), rows.end(), qq) == rows.end()) rows.push_back(qq);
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
void Sampler::set_logits(const std::vector<double>& theta) { impl_->set_logits(theta); }
void Sampler::set_generator(const Model& g) {
  if (g.n_obs() != impl_->nO || g.n_actions() != impl_->nA || g.observations != impl_->observations ||
      g.actions != impl_->actions)
    throw InputError(g.file, "", "the generating model must have the same observations and actions as the model",
                     "give a variant of the same model");
  impl_->build_generator(g);
}
SampledEstimate Sampler::estimate(const SamplerOptions& o) const { return impl_->estimate(o); }
std::vector<SampledPath> Sampler::paths(const SamplerOptions& o, int type) const {
  const Impl& I = *impl_;
  if (type < 0 || type >= static_cast<int>(I.support.size()))
    throw InputError("", "--type", "there is no type " + std::to_string(type + 1), "give 1 .. |S0|");
  const int start = I.gen.N == I.N ? I.support[type] : type;  // a generator lists the types first
  std::vector<SampledPath> out(o.samples);
  std::vector<std::uint16_t> codes(o.horizon + 1);
  std::vector<int> visits(o.horizon + 1);
  for (int k = 0; k < o.samples; ++k) {
    Stream rng(o.seed, static_cast<std::uint64_t>(k));
    I.sample_path(rng, o.horizon, codes.data(), visits.data(), start);
    for (int c : codes) {
      out[k].actions.push_back(c / I.nO);
      out[k].observations.push_back(c % I.nO);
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

// The sampled estimator: trajectories drawn one at a time, sorted, and filtered once per
// distinct prefix (the forward vectors over (s0, s) kept sparse), each ending in a dot product
// with a policy-independent suffix table; tables built once per Sampler.
#include "apx/sampler.hpp"
#include "apx/hash.hpp"

#include <algorithm>
#include <cmath>
#include <functional>

#include "apx/error.hpp"
#include <thread>

namespace apx {

namespace {
// SplitMix64: a counter-based stream per (seed, trajectory).
struct Stream : hash::SplitMix64 {
  Stream(std::uint64_t seed, std::uint64_t k) : SplitMix64{seed * hash::kGolden ^ (k + 0x632be59bd9b4e019ull)} { next(); }
};

// The first index whose cumulative probability exceeds u (the last one when rounding leaves
// the total just below u).
// Counted without branches (cdf is nondecreasing: the count of entries <= u is that index);
// the outcome of a draw is what a branch would mispredict.
inline int draw(const double* cdf, int n, double u) {
  int i = 0;
  for (int k = 0; k < n - 1; ++k) i += u >= cdf[k];
  return i;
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
  std::vector<double> emit_code;                     // [(a*nO+o)*N+s]: one code's column, contiguous
  std::vector<int> in_begin, in_from;                // CSR columns of P(s'|s) (N <= 64 only)
  std::vector<double> in_p;
  std::vector<int> next;                             // [q*nO+o]
  std::vector<double> pi, pi_cdf;                    // [q*nA+a]

  Impl(const Model& m, const Policy& p)
      : N(m.n_states()), nO(m.n_obs()), nA(m.n_actions()), S(static_cast<int>(m.initial_support.size())),
        nQ(p.n_memory()), observations(m.observations), actions(m.actions), support(m.initial_support) {
    for (const auto& x : m.initial) mu.push_back(x.convert_to<double>());
    emit_code.assign(static_cast<std::size_t>(nA) * nO * N, 0.0);
    trans_begin.push_back(0);
    for (int s = 0; s < N; ++s) {
      for (int t = 0; t < N; ++t)
        if (m.transition[s][t] != 0) {
          trans_to.push_back(t);
          trans_p.push_back(m.transition[s][t].convert_to<double>());
        }
      trans_begin.push_back(static_cast<int>(trans_to.size()));
      for (int a = 0; a < nA; ++a)
        for (int o = 0; o < nO; ++o)
          emit_code[static_cast<std::size_t>(a * nO + o) * N + s] = m.emission[s][a][o].convert_to<double>();
    }
    for (int q = 0; q < nQ; ++q)
      for (int o = 0; o < nO; ++o) next.push_back(p.next[q][o]);
    build_generator(m);
    build_suffix_table();
    if (N <= 64) {
      for (int x = 0; x < N; ++x) {
        std::uint64_t r = 0;
        for (int e = trans_begin[x]; e < trans_begin[x + 1]; ++e) r |= 1ull << trans_to[e];
        reach.push_back(r);
      }
      in_begin.assign(N + 1, 0);
      for (int t : trans_to) ++in_begin[t + 1];
      for (int y = 0; y < N; ++y) in_begin[y + 1] += in_begin[y];
      in_from.resize(trans_to.size());
      in_p.resize(trans_to.size());
      std::vector<int> fill(in_begin.begin(), in_begin.end() - 1);
      for (int x = 0; x < N; ++x)  // sources in increasing order within each column
        for (int e = trans_begin[x]; e < trans_begin[x + 1]; ++e) {
          const int k = fill[trans_to[e]]++;
          in_from[k] = x;
          in_p[k] = trans_p[e];
        }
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
    std::vector<double> weighted;  // [x * L + l]: alpha * emission, zero outside the live states
  };
  std::vector<std::uint64_t> reach;  // [x]: bit mask of P(.|x)'s support (N <= 64)

  // The same step for N <= 64 and a fixed lane count: weight by the emission into a dense
  // scratch, then pull each reachable state's mass over its in-edges (one store per state and
  // the sum kept in registers; pushing along out-edges chained loads and stores on the same
  // targets). No clearing is needed: only the states in `to.sup` are read later.
  template <int W>
  void step_pull(const Level& from, int code, Level& to, Scratch& w) const {
    constexpr int L = W;
    const double* ec = &emit_code[static_cast<std::size_t>(code) * N];
    double* v = w.weighted.data();
    // Branch-free: whether the emission is zero is hard to predict, and a zero weight writes
    // the zeros the scratch holds anyway.
    std::uint64_t live = 0, mask = 0;
    double lane_total[L] = {};
    for (int x : from.sup) {
      const double e = ec[x] * from.scale;
      const double* al = &from.alpha[x * L];
      double* vx = &v[x * L];
      for (int l = 0; l < L; ++l) lane_total[l] += vx[l] = al[l] * e;
      const std::uint64_t on = 0 - static_cast<std::uint64_t>(e != 0);
      live |= (1ull << x) & on;
      mask |= reach[x] & on;
    }
    double total = 0;
    for (int l = 0; l < L; ++l) total += lane_total[l];
    to.sup.clear();
    for (std::uint64_t m = mask; m; m &= m - 1) {
      const int y = __builtin_ctzll(m);
      double acc[L] = {};
      for (int k = in_begin[y]; k < in_begin[y + 1]; ++k) {
        const double p = in_p[k];
        const double* vx = &v[in_from[k] * L];
        for (int l = 0; l < L; ++l) acc[l] += vx[l] * p;
      }
      for (int l = 0; l < L; ++l) to.alpha[y * L + l] = acc[l];
      to.sup.push_back(y);
    }
    for (std::uint64_t m = live; m; m &= m - 1) {
      const int x = __builtin_ctzll(m);
      for (int l = 0; l < L; ++l) v[x * L + l] = 0;
    }
    to.scale = 1.0 / total;
  }

  // level t -> level t + 1 for the code (a, o), any size: push along out-edges.
  template <int W>
  void step(const Level& from, int code, Level& to, Scratch& w) const {
    const int L = W ? W : S;
    const double* ec = &emit_code[static_cast<std::size_t>(code) * N];
    const bool small = N <= 64;
    std::uint64_t mask = 0;
    for (int x : to.sup)
      for (int l = 0; l < L; ++l) to.alpha[x * L + l] = 0;
    to.sup.clear();
    double total = 0;
    for (int x : from.sup) {
      const double e = ec[x] * from.scale;
      if (e == 0) continue;
      const double* al = &from.alpha[x * L];
      double local[W ? W : 1];
      double* v = W ? local : w.lane.data();
      double sum = 0;
      for (int l = 0; l < L; ++l) sum += v[l] = al[l] * e;
      if (sum == 0) continue;
      total += sum;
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
    if (small)
      for (; mask; mask &= mask - 1) to.sup.push_back(__builtin_ctzll(mask));
    else
      for (int x : to.sup) w.marked[x] = 0;
    to.scale = 1.0 / total;
  }

  // The last `suffix_depth` steps of every trajectory end in one dot product with a table built
  // once per model: for the codes c_1..c_d (indices among the codes some state can emit),
  //   beta(c_1..c_d)[x] = E(c_1|x) sum_y P(y|x) beta(c_2..c_d)[y],  beta(c)[x] = E(c|x),
  // so that P(s0, y) is proportional to sum_x alpha_{T+1-d}(s0, x) beta(c_{T+1-d..T})[x]. The
  // table does not depend on the policy, and it removes the widest levels of the prefix tree.
  int suffix_depth = 1, n_emittable = 0;
  std::vector<int> emittable_index;  // [code]: its index among the emittable codes, or -1
  std::vector<std::vector<double>> suffix_tables;  // [d - 1][index * N + x], index in base n_emittable, c_1 first

  void build_suffix_table() {
    const int C = nA * nO;
    emittable_index.assign(C, -1);
    std::vector<int> code_of;
    for (int c = 0; c < C; ++c)
      for (int x = 0; x < N; ++x)
        if (emit_code[static_cast<std::size_t>(c) * N + x] != 0) {
          emittable_index[c] = n_emittable++;
          code_of.push_back(c);
          break;
        }
    constexpr double kTableBytes = 1 << 20;  // stays in the L2 cache
    suffix_depth = 1;
    while (suffix_depth < 6 && std::pow(n_emittable, suffix_depth + 1) * N * 8.0 <= kTableBytes) ++suffix_depth;
    std::vector<double> table(static_cast<std::size_t>(n_emittable) * N);
    for (int i = 0; i < n_emittable; ++i)
      std::copy_n(&emit_code[static_cast<std::size_t>(code_of[i]) * N], N, &table[static_cast<std::size_t>(i) * N]);
    std::vector<double> pushed(N);
    suffix_tables.clear();
    suffix_tables.push_back(table);
    for (int depth = 1; depth < suffix_depth; ++depth) {
      const std::size_t rows = table.size() / N;
      std::vector<double> longer(rows * n_emittable * N);
      for (std::size_t r = 0; r < rows; ++r) {
        const double* b = &table[r * N];
        for (int x = 0; x < N; ++x) {
          double sum = 0;
          for (int e = trans_begin[x]; e < trans_begin[x + 1]; ++e) sum += trans_p[e] * b[trans_to[e]];
          pushed[x] = sum;
        }
        for (int i = 0; i < n_emittable; ++i) {
          const double* ec = &emit_code[static_cast<std::size_t>(code_of[i]) * N];
          double* out = &longer[(i * rows + r) * N];
          for (int x = 0; x < N; ++x) out[x] = ec[x] * pushed[x];
        }
      }
      table.swap(longer);
      suffix_tables.push_back(table);
    }
  }

  // H(S0 | Y = y) of trajectories order[first..last) (sorted by their codes): the filter runs
  // once per distinct prefix up to level T + 1 - d, as a depth-first walk of the prefix tree,
  // and each trajectory ends with the suffix table's dot product.
  template <int W>
  void entropies(const std::vector<int>& order, std::size_t first, std::size_t last, const std::uint16_t* codes, int T,
                 double log_scale, std::vector<double>& h) const {
    const int L = W ? W : S;
    const int d = std::min(suffix_depth, T + 1), top = T + 1 - d;
    Scratch w;
    w.level.resize(top + 1);
    for (auto& lv : w.level) lv.alpha.assign(static_cast<std::size_t>(L) * N, 0.0);
    w.marked.assign(N, 0);
    w.lane.assign(L, 0.0);
    w.post.assign(L, 0.0);
    w.weighted.assign(static_cast<std::size_t>(L) * N, 0.0);
    constexpr bool pull_ok = W > 0;
    const bool pull = pull_ok && N <= 64;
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
      prev = c;
      for (int t = common; t < top; ++t) {
        if constexpr (pull_ok) {
          if (pull) {
            step_pull<W>(w.level[t], c[t], w.level[t + 1], w);
            continue;
          }
        }
        step<W>(w.level[t], c[t], w.level[t + 1], w);
      }
      std::size_t index = 0;
      bool possible = true;
      for (int t = top; t <= T; ++t) {
        const int k = emittable_index[c[t]];
        possible = possible && k >= 0;
        index = index * n_emittable + static_cast<std::size_t>(std::max(k, 0));
      }
      std::fill(w.post.begin(), w.post.end(), 0.0);
      if (possible) {
        const double* beta = &suffix_tables[d - 1][index * N];
        const Level& lv = w.level[top];
        for (int x : lv.sup)
          for (int l = 0; l < L; ++l) w.post[l] += lv.alpha[x * L + l] * beta[x];
      }
      double total = 0;
      for (int j = 0; j < S; ++j) total += w.post[j];
      double hy = 0;  // a sequence the model cannot emit (from another generator) counts 0
      for (int j = 0; j < S; ++j) {
        const double pj = w.post[j] / total;
        if (pj > 0) hy -= pj * std::log(pj) * log_scale;
      }
      h[order[i]] = hy;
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
    int bits = 1;
    while ((1 << bits) < nA * nO) ++bits;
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
    std::vector<int> rows, row_seen(o.gradient ? nQ : 0, -1);
    for (int k = 0; k < M; ++k) {
      hs += h[k];
      h2 += h[k] * h[k];
      if (!o.gradient) continue;
      // grad log P_theta(y) = sum_t (e_{a_t} - pi(.|q_t)) in row q_t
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
void Sampler::set_logits(const std::vector<double>& theta) { impl_->set_logits(theta); }
void Sampler::set_generator(const Model& g) {
  if (g.n_obs() != impl_->nO || g.n_actions() != impl_->nA || g.observations != impl_->observations ||
      g.actions != impl_->actions)
    throw InputError(g.file, "", "the generating model must have the same observations and actions as the model",
                     "give a variant of the same model");
  if (g.initial_support.size() != impl_->support.size())
    throw InputError(g.file, "/initial",
                     "has " + std::to_string(g.initial_support.size()) + " initial states, the model " +
                         std::to_string(impl_->support.size()) + " (the types correspond by their order)",
                     "give a variant of the same model");
  impl_->build_generator(g);
}
SampledEstimate Sampler::estimate(const SamplerOptions& o) const { return impl_->estimate(o); }
std::vector<SampledPath> Sampler::paths(const SamplerOptions& o, int type) const {
  const Impl& I = *impl_;
  if (type < 0 || type >= static_cast<int>(I.support.size()))
    throw InputError("", "{type}", "there is no type " + std::to_string(type + 1), "give 1 .. |S0|");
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

#include "posterior_filter.hpp"

#include <algorithm>
#include <cmath>

namespace apx::sampling {

PosteriorFilter::PosteriorFilter(const Model& m)
    : N(m.n_states()), nO(m.n_obs()), nA(m.n_actions()), S(static_cast<int>(m.initial_support.size())),
      observations(m.observations), actions(m.actions), support(m.initial_support) {
  for (const auto& x : m.initial) mu.push_back(x.convert_to<double>());
  emit_code.assign(static_cast<std::size_t>(nA) * nO * N, 0.0);
  for (int s = 0; s < N; ++s)
    for (int a = 0; a < nA; ++a)
      for (int o = 0; o < nO; ++o) emit_code[static_cast<std::size_t>(a * nO + o) * N + s] = m.emission[s][a][o].convert_to<double>();
  chains.resize(static_cast<std::size_t>(m.n_transition_matrices()));
  for (int c = 0; c < nA * nO; ++c) chain_of.push_back(m.transition_index(c / nO));
  for (int a = 0; a < m.n_transition_matrices(); ++a) {
    Chain& ch = chains[static_cast<std::size_t>(a)];
    const auto& P = m.transition_of(a);
    ch.trans_begin.push_back(0);
    for (int s = 0; s < N; ++s) {
      for (int t = 0; t < N; ++t)
        if (P[s][t] != 0) {
          ch.trans_to.push_back(t);
          ch.trans_p.push_back(P[s][t].convert_to<double>());
        }
      ch.trans_begin.push_back(static_cast<int>(ch.trans_to.size()));
    }
    if (N <= 64) {
      for (int x = 0; x < N; ++x) {
        std::uint64_t r = 0;
        for (int e = ch.trans_begin[x]; e < ch.trans_begin[x + 1]; ++e) r |= 1ull << ch.trans_to[e];
        ch.reach.push_back(r);
      }
      ch.in_begin.assign(N + 1, 0);
      for (int t : ch.trans_to) ++ch.in_begin[t + 1];
      for (int y = 0; y < N; ++y) ch.in_begin[y + 1] += ch.in_begin[y];
      ch.in_from.resize(ch.trans_to.size());
      ch.in_p.resize(ch.trans_to.size());
      std::vector<int> fill(ch.in_begin.begin(), ch.in_begin.end() - 1);
      for (int x = 0; x < N; ++x)  // sources in increasing order within each column
        for (int e = ch.trans_begin[x]; e < ch.trans_begin[x + 1]; ++e) {
          const int k = fill[ch.trans_to[e]]++;
          ch.in_from[k] = x;
          ch.in_p[k] = ch.trans_p[e];
        }
    }
  }
  build_suffix_table();
}

void PosteriorFilter::entropies(const std::vector<int>& order, std::size_t first, std::size_t last, const std::uint16_t* codes,
                                int T, double log_scale, std::vector<double>& h) const {
  switch (lanes()) {
    case 1: entropies_lanes<1>(order, first, last, codes, T, log_scale, h); break;
    case 2: entropies_lanes<2>(order, first, last, codes, T, log_scale, h); break;
    case 4: entropies_lanes<4>(order, first, last, codes, T, log_scale, h); break;
    case 8: entropies_lanes<8>(order, first, last, codes, T, log_scale, h); break;
    default: entropies_lanes<0>(order, first, last, codes, T, log_scale, h); break;
  }
}

// The same step for N <= 64 and a fixed lane count: weight by the emission into a dense
// scratch, then pull each reachable state's mass over its in-edges (one store per state and
// the sum kept in registers; pushing along out-edges chained loads and stores on the same
// targets). No clearing is needed: only the states in `to.sup` are read later.
template <int W>
void PosteriorFilter::step_pull(const Level& from, int code, Level& to, Scratch& w) const {
  constexpr int L = W;
  const double* ec = &emit_code[static_cast<std::size_t>(code) * N];
  const Chain& ch = chain(code);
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
    mask |= ch.reach[x] & on;
  }
  double total = 0;
  for (int l = 0; l < L; ++l) total += lane_total[l];
  to.sup.clear();
  for (std::uint64_t m = mask; m; m &= m - 1) {
    const int y = __builtin_ctzll(m);
    double acc[L] = {};
    for (int k = ch.in_begin[y]; k < ch.in_begin[y + 1]; ++k) {
      const double p = ch.in_p[k];
      const double* vx = &v[ch.in_from[k] * L];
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
void PosteriorFilter::step(const Level& from, int code, Level& to, Scratch& w) const {
  const int L = W ? W : S;
  const double* ec = &emit_code[static_cast<std::size_t>(code) * N];
  const Chain& ch = chain(code);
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
    const int e0 = ch.trans_begin[x], e1 = ch.trans_begin[x + 1];
    for (int e2 = e0; e2 < e1; ++e2) {
      const double p = ch.trans_p[e2];
      double* fr = &to.alpha[ch.trans_to[e2] * L];
      for (int l = 0; l < L; ++l) fr[l] += v[l] * p;
    }
    if (small) {
      mask |= ch.reach[x];
    } else {
      for (int e2 = e0; e2 < e1; ++e2)
        if (!w.marked[ch.trans_to[e2]]) w.marked[ch.trans_to[e2]] = 1, to.sup.push_back(ch.trans_to[e2]);
    }
  }
  if (small)
    for (; mask; mask &= mask - 1) to.sup.push_back(__builtin_ctzll(mask));
  else
    for (int x : to.sup) w.marked[x] = 0;
  to.scale = 1.0 / total;
}

void PosteriorFilter::build_suffix_table() {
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
  // pushed[m][x] = sum_y P(y | x, a) b[y] for each chain m (the action of the code prepended)
  std::vector<std::vector<double>> pushed(chains.size(), std::vector<double>(N));
  suffix_tables.clear();
  suffix_tables.push_back(table);
  for (int depth = 1; depth < suffix_depth; ++depth) {
    const std::size_t rows = table.size() / N;
    std::vector<double> longer(rows * n_emittable * N);
    for (std::size_t r = 0; r < rows; ++r) {
      const double* b = &table[r * N];
      for (std::size_t m = 0; m < chains.size(); ++m)
        for (int x = 0; x < N; ++x) {
          const Chain& ch = chains[m];
          double sum = 0;
          for (int e = ch.trans_begin[x]; e < ch.trans_begin[x + 1]; ++e) sum += ch.trans_p[e] * b[ch.trans_to[e]];
          pushed[m][x] = sum;
        }
      for (int i = 0; i < n_emittable; ++i) {
        const double* ec = &emit_code[static_cast<std::size_t>(code_of[i]) * N];
        const std::vector<double>& pu = pushed[static_cast<std::size_t>(chain_of[static_cast<std::size_t>(code_of[i])])];
        double* out = &longer[(i * rows + r) * N];
        for (int x = 0; x < N; ++x) out[x] = ec[x] * pu[x];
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
void PosteriorFilter::entropies_lanes(const std::vector<int>& order, std::size_t first, std::size_t last, const std::uint16_t* codes, int T,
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


}  // namespace apx::sampling

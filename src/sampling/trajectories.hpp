// The sampled estimator's trajectories: y ~ M_theta drawn one at a time from a counter-based
// random stream per (seed, trajectory), by the policy pi(a | q) (probabilities or softmax of
// logits, in doubles) and a generating process (the model, or a variant of it). Internal to
// the sampler (src/sampling/sampler.cpp); inline, since drawing is the estimator's inner loop.
#pragma once
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#include "apx/common/hash.hpp"
#include "apx/model/model.hpp"
#include "apx/model/policy.hpp"

namespace apx::sampling {

// A counter-based stream per (seed, trajectory) (hash.hpp).
struct Stream : hash::SplitMix64 {
  Stream(std::uint64_t seed, std::uint64_t k) : SplitMix64(hash::trajectory_stream(seed, k)) {}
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


// The policy and the process that generate trajectories.
class TrajectorySource {
 public:
  int nO = 0, nA = 0, nQ = 0;
  std::vector<int> next;              // [q*nO+o]
  std::vector<double> pi, pi_cdf;     // [q*nA+a]

  TrajectorySource(const Model& m, const Policy& p) : nO(m.n_obs()), nA(m.n_actions()), nQ(p.n_memory()) {
    for (int q = 0; q < nQ; ++q)
      for (int o = 0; o < nO; ++o) next.push_back(p.next[q][o]);
    build_generator(m);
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

  // A sampled trajectory: its queries and observations (code a * |O| + o per step) and the
  // (q, a) it visited. The hidden states are drawn too but only the codes matter afterwards.
  // The process that generates the trajectories: this model, or another one (set_generator).
  struct Generator {
    int N = 0;
    std::vector<int> row_base;  // [a]: the transition rows action a uses start at row_base[a] + s
    std::vector<double> initial_cdf, trans_cdf, emit_cdf;
    std::vector<int> trans_begin, trans_to;
  };
  Generator gen;
  void build_generator(const Model& g) {
    gen = Generator();
    gen.N = g.n_states();
    for (int a = 0; a < nA; ++a) gen.row_base.push_back(g.transition_index(a) * gen.N);
    double c = 0;
    for (const auto& x : g.initial) gen.initial_cdf.push_back(c += x.convert_to<double>());
    gen.trans_begin.push_back(0);
    for (int a = 0; a < g.n_transition_matrices(); ++a)
      for (int s = 0; s < gen.N; ++s) {
        double cum = 0;
        for (int t = 0; t < gen.N; ++t)
          if (g.transition_of(a)[s][t] != 0) {
            gen.trans_to.push_back(t);
            gen.trans_cdf.push_back(cum += g.transition_of(a)[s][t].convert_to<double>());
          }
        gen.trans_begin.push_back(static_cast<int>(gen.trans_to.size()));
      }
    for (int s = 0; s < gen.N; ++s) {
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
        const int row = G.row_base[a] + s;  // s_{t+1} ~ P(. | s_t, a_t)
        const int b = G.trans_begin[row];
        s = G.trans_to[b + draw(&G.trans_cdf[b], G.trans_begin[row + 1] - b, rng.uniform())];
        q = next[q * nO + obs];
      }
    }
  }

};

}  // namespace apx::sampling

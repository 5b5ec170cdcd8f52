// The sampled estimator's posteriors: H(S0 | Y = y) of each sampled trajectory, in doubles. The
// trajectories come sorted by their codes, so the forward filter runs once per distinct prefix
// (a depth-first walk of the prefix tree, the vectors of every initial state side by side and
// sparse), and the last steps end in one dot product with a policy-independent suffix table.
// Internal to the sampler (src/sampling/sampler.cpp).
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "apx/model/model.hpp"

namespace apx::sampling {

class PosteriorFilter {
 public:
  explicit PosteriorFilter(const Model& m);

  // h[order[i]] = H(S0 | Y = y_{order[i]}) (times log_scale) for i in [first, last); codes holds
  // each trajectory's T + 1 codes a * |O| + o, and `order` sorts them (equal prefixes adjacent).
  void entropies(const std::vector<int>& order, std::size_t first, std::size_t last, const std::uint16_t* codes, int T,
                 double log_scale, std::vector<double>& h) const;

  int N, nO, nA, S;
  std::vector<std::string> observations, actions;
  std::vector<int> support;  // S_0

 private:
  std::vector<double> mu;                // over states
  // One transition matrix in the paper's class, one per action in a general POMDP (chain(code)).
  struct Chain {
    std::vector<int> trans_begin;        // CSR rows of P(s'|s)
    std::vector<int> trans_to;
    std::vector<double> trans_p;
    std::vector<int> in_begin, in_from;  // CSR columns of P(s'|s) (N <= 64 only)
    std::vector<double> in_p;
    std::vector<std::uint64_t> reach;    // [x]: bit mask of P(.|x)'s support (N <= 64)
  };
  std::vector<Chain> chains;   // [Model::transition_index(a)]
  std::vector<int> chain_of;   // [code]: its action's chain
  const Chain& chain(int code) const { return chains[static_cast<std::size_t>(chain_of[static_cast<std::size_t>(code)])]; }
  std::vector<double> emit_code;         // [(a*nO+o)*N+s]: one code's column, contiguous
  // The last `suffix_depth` steps of every trajectory end in one dot product with a table built
  // once per model: for the codes c_1..c_d (indices among the codes some state can emit),
  //   beta(c_1..c_d)[x] = E(c_1|x) sum_y P(y|x, a_1) beta(c_2..c_d)[y],  beta(c)[x] = E(c|x),
  // so that P(s0, y) is proportional to sum_x alpha_{T+1-d}(s0, x) beta(c_{T+1-d..T})[x]. The
  // table does not depend on the policy, and it removes the widest levels of the prefix tree.
  int suffix_depth = 1, n_emittable = 0;
  std::vector<int> emittable_index;  // [code]: its index among the emittable codes, or -1
  std::vector<std::vector<double>> suffix_tables;  // [d - 1][index * N + x], index in base n_emittable, c_1 first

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


  int lanes() const { return S <= 1 ? 1 : S <= 2 ? 2 : S <= 4 ? 4 : S <= 8 ? 8 : S; }
  void build_suffix_table();
  template <int W>
  void step_pull(const Level& from, int code, Level& to, Scratch& w) const;
  template <int W>
  void step(const Level& from, int code, Level& to, Scratch& w) const;
  template <int W>
  void entropies_lanes(const std::vector<int>& order, std::size_t first, std::size_t last, const std::uint16_t* codes, int T,
                       double log_scale, std::vector<double>& h) const;
};

}  // namespace apx::sampling

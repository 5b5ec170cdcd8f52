// Certified bounds on H(S0 | Y_{0:T}) without intervals: two inductions over unnormalised
// beliefs F(s0, s_t) = P(s0, s_t, history), one with every operation rounded down, one rounded up.
//
// Why one-sided rounding suffices: with G(u) = sum_j u_j log(sum_k u_k / u_j) (|u| times the
// entropy of u/|u|), the value W_T(F) = sum_o G(u_{a,o}) and every W_t built from it by sums,
// minima over actions or expectations under a policy is concave and homogeneous of degree 1,
// hence superadditive, hence nondecreasing in F >= 0. So a vector below F (rounded down, and
// merged with others by componentwise minimum) gives a value below W(F), and symmetrically above.
// The logarithm is bounded by numbers/directed.hpp's table and series; no libm call is trusted.
//
// Beliefs whose entries agree on a 2^-40 grid (and, for a policy, whose memory states agree) share
// one node; the last step's beliefs are evaluated as they arise, unmerged. A policy's gradient and
// Hessian come from count masses by the score identity (BoundsResult::gradient_*, hessian_*).
#pragma once
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "apx/numbers/enclosure.hpp"
#include "apx/runtime/run_control.hpp"
#include "apx/model/model.hpp"
#include "apx/model/policy.hpp"

namespace apx {

struct BoundsOptions {
  int horizon = 0;
  bool certified = true;       // false: one pass rounding to nearest (uncertified double)
  bool log2 = true;            // bits; false: nats
  int threads = 2;             // >= 2: the two passes run side by side
  double max_beliefs = 5e6;    // refuse a step with more distinct beliefs
  // the option a refusal names as this budget (error.hpp): a caller whose own request calls it
  // otherwise (EngineOptions::max_work) says so
  std::string max_beliefs_name = "max_beliefs";
  double max_seconds = 0;      // a wall-clock limit, enforced while running (TimeLimitReached); 0: none
  // Beliefs whose normalised entries agree on a 2^-merge_bits grid share a node (the lower pass
  // keeps their componentwise minimum, the upper pass the maximum). Any grid is sound; a coarser
  // one merges more, so it is faster and its enclosures are wider.
  int merge_bits = 40;
  bool extract_policy = true;  // optimum: the optimal policy (as a Policy when it fits, else its table rows)
  double max_policy_histories = static_cast<double>(kMaxMemoryStates);  // larger: table rows only
  bool gradient = false;       // policy: also the gradient in the logits (see BoundsResult::gradient_*)
  bool hessian = false;        // policy: also the Hessian (BoundsResult::hessian_*); implies the gradient
  double max_memory = 0;       // the Hessian's pair masses: refuse past these bytes (0: default_max_memory())
  bool posterior = false;      // policy: also the expected posterior of the true type per step
  ProgressFn progress;
  LevelCheckpoint checkpoint;  // per-level checkpoints of the forward induction (run_control.hpp)
  // Bounds at any horizon (a policy's H; docs/horizon.md): the levels are built one by one, each
  // bounded from its own beliefs, and the run stops at the horizon, once upper - lower <= gap,
  // or where the next level does not fit, with the best bounds so far, never a refusal. The
  // horizon may be kInfiniteHorizon. Nodes whose own gap is small are left unexpanded
  // (FrontierReport::cut_mass).
  bool frontier = false;
  double gap = 0;  // frontier: the target, in the result's unit (bits when log2)
  // The optimum past what fits: the lower pass's leaves are the genie's (FrontierWalk's L), so its
  // value is a lower bound on the optimum at every horizon >= this one (docs/horizon.md, Theorem 6).
  bool genie_leaf = false;
  // frontier, genie_leaf: [state] its class under future_classes (below); empty: each state its own class
  std::vector<int> future_class;
};

// What a frontier run did (BoundsOptions::frontier).
struct FrontierReport {
  bool used = false;
  int depth = 0;             // the deepest level bounded (a level t holds the beliefs after o_0..o_{t-1})
  bool reached = false;      // depth is the horizon: the bounds are the ordinary ones there
  double cut_mass = 0;       // probability of the histories whose beliefs were not expanded to the horizon
  std::uint64_t unexpanded = 0;  // nodes left unexpanded before the last level, both passes' most
  std::string stopped;       // "horizon", "gap", "budget", "stalled", "time", "expanded" (nothing left to expand)
  int classes = 0;           // the classes the lower bound conditions on
  // per level t = 0 .. depth: the certified bounds that level gives (result's unit)
  std::vector<double> level_lower, level_upper;
};

struct BoundsResult {
  double lower = 0, upper = 0;                 // lower <= H <= upper (certified); equal when uncertified
  // merged beliefs at steps 0 .. T-1; the optimum adds step T's distinct beliefs (counted by the
  // 64-bit hash of their merge keys: a count only, they are evaluated unmerged)
  std::vector<std::uint64_t> nodes_per_step;
  std::uint64_t leaves = 0;                    // beliefs of step T evaluated (unmerged)
  // Over MPI ranks (ranks.hpp): the bytes the ranks sent each other to build each step 1 .. T-1,
  // all ranks and both passes together; empty in one process.
  std::vector<std::uint64_t> exchanged_per_step;
  // Policy with gradient: d H / d theta_{q,a} in [gradient_lower, gradient_upper] at q * |A| + a, by
  // the score identity dH/dtheta_{q,a} = A_{q,a} - pi(a|q) sum_b A_{q,b}, A_{q,a} = sum_y P(y) h(y)
  // N_{q,a}(y) (h: posterior entropy, N: visits of memory q with action a), which holds because
  // P(s0 | y) does not depend on theta; each A is nonnegative and nondecreasing in the belief, so
  // the two passes bound it like H.
  std::vector<double> gradient_lower, gradient_upper;
  // Policy with Hessian: d2 H / d theta_i d theta_j in [hessian_lower, hessian_upper], D x D
  // row-major (symmetric), from A and B_ij = sum_y P(y) h(y) N_i(y) N_j(y) (score_identity.hpp).
  // B is nonnegative and nondecreasing in the belief like A: each node carries the pair masses
  // sum_h kappa_h N_i(h) N_j(h) of its histories beside their count masses, so the two passes
  // bound B too; the combination is enclosed in double intervals.
  std::vector<double> hessian_lower, hessian_upper;
  // Policy with posterior: E[P(S0 = k | Y_{0:t}) | S0 = k] in [posterior_lower, posterior_upper]
  // at t * |S0| + k (k in the order of Model::initial_support), t = 0..T, through
  // 1 - sum_y R_k(P(., y)) / P(S0 = k) with R_k(u) = u_k v / (u_k + v), v = sum_{j != k} u_j,
  // concave, homogeneous and nondecreasing, so bounded by the two passes like H.
  std::vector<double> posterior_lower, posterior_upper;
  Policy policy;                               // optimum: the upper pass's choices (memory K = T), when it fits
  // optimum, when the K = T policy does not fit: its rows (observation history -> action) for the
  // histories that occur under it, sorted (at most 10^6)
  std::vector<std::pair<std::vector<int>, int>> table_rows;
  std::vector<char> reachable;                 // [memory state]: the history occurs under that policy
  FrontierReport frontier;
  double seconds = 0;
};

// min over all observation-based policies of H(S0 | Y_{0:T}).
BoundsResult bounds_optimum(const Model& m, const BoundsOptions& o);
// H(S0 | Y_{0:T}) under the policy p.
BoundsResult bounds_policy_entropy(const Model& m, const Policy& p, const BoundsOptions& o);

// A partition of the states under which states of one class have the same law of future
// observations under every sequence of actions (a probabilistic bisimulation: equal emission rows
// and equal probabilities into every class, for every action), the coarsest such, by partition
// refinement in exact rationals: [state] its class, classes numbered from 0 in order of first
// appearance. Any such partition lets the genie reveal the class rather than the state
// (docs/horizon.md, Theorem 3).
std::vector<int> future_classes(const Model& m);

// pi(a | q) rounded down (direction < 0), up (> 0) or to nearest (0), as [q * |A| + a]; logits
// through MPFR with the direction carried through exp, sum and reciprocal.
std::vector<double> policy_probability_bounds(const Policy& p, int direction);

}  // namespace apx

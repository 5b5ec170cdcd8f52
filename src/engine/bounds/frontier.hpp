// Bounds at any horizon (BoundsOptions::frontier; the mathematics and its proofs: docs/horizon.md).
// A pass builds the levels of the induction one by one. The subtree below a node of mass K and
// belief g contributes, at every horizon T >= t (infinity included), between
//   K L(g) = K sum_a pi(a|q) sum_o sum_C G(w_{a,o,C}),  w_{a,o,C}(s0) = sum_x g(s0, x) e(o|x,a) P(C|x,a)
// (a genie that also reveals the class C of S_{t+1}: Theorems 2 and 3) and
//   K U(g) = K sum_a pi(a|q) sum_o G(u_{a,o})          (H(S0 | Y_{0:t}): Theorem 1),
// so a level's nodes, plus the nodes left unexpanded above it, bound H. This walk keeps those
// sums (exact, rounded once in the pass's direction), picks the nodes a level expands, and decides
// when the pass stops: at the horizon, once its own gap is at most half the target, when the
// gap has stalled, or where the next level does not fit. Nothing depends on the clock but the
// user's --max-seconds.
// Internal to src/engine/bounds/.
#pragma once
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numeric>
#include <string>
#include <vector>

#include "apx/engine/bounds.hpp"
#include "apx/runtime/ranks.hpp"
#include "block_sums.hpp"
#include "exact_sums.hpp"

namespace apx::engine {

// A pass's frontier outcome (nats, rounded in the pass's direction).
struct FrontierPass {
  std::vector<double> level_lower, level_upper;  // per level bounded
  double best_lower = 0, best_upper = HUGE_VAL;  // the largest lower, the smallest upper
  double cut_mass = 0;
  std::uint64_t unexpanded = 0;
  bool reached = false;
  std::string stopped;
  std::vector<std::uint64_t> nodes_per_step;  // merged beliefs per level built
};

class FrontierWalk {
 public:
  // A level's children (before merging) allowed per distinct belief the budget allows.
  static constexpr double kChildrenPerBelief = 4;
  // The gap has stalled when it shrank by less than 1% over this many levels (a gap that falls
  // geometrically by less than 1/8% a level stops here too, with its bounds).
  static constexpr int kStallLevels = 8;

  FrontierWalk(const BoundsOptions& o, int horizon) : horizon_(horizon), max_beliefs_(o.max_beliefs) {
    target_ = o.log2 ? o.gap * std::log(2.0) : o.gap;  // nats
    frozen_.resize(3);
    budget_ = kChildrenPerBelief * o.max_beliefs;
  }

  // Level t's nodes, one by one: mass K, U(g), L(g) and how many children it would have;
  // at_horizon: t is the horizon, where the level's U is H itself.
  void begin_level(std::size_t nodes, bool at_horizon) {
    at_horizon_ = at_horizon;
    level_.resize(3);
    mass_.clear(), upper_.clear(), lower_.clear(), children_.clear();
    mass_.reserve(nodes), upper_.reserve(nodes), lower_.reserve(nodes), children_.reserve(nodes);
  }
  void add(double mass, double upper, double lower, std::uint32_t children) {
    const double ku = mass * upper, kl = mass * lower;
    mass_.push_back(mass), upper_.push_back(ku), lower_.push_back(kl), children_.push_back(children);
    level_.add(0, at_horizon_ ? ku : kl);
    level_.add(1, ku);
  }
  // The level is complete: its bounds, with the unexpanded nodes above it.
  void end_level() {
    BlockSums total;  // over ranks: every rank's share, added exactly (collective)
    total.resize(3);
    total.total = frozen_;
    total.total.add(level_);
    const std::vector<double> v = total.sums(channel_, channel_ >= 0);
    out_.level_lower.push_back(std::max(v[0], 0.0));
    out_.level_upper.push_back(v[1]);
    out_.best_lower = std::max(out_.best_lower, out_.level_lower.back());
    out_.best_upper = std::min(out_.best_upper, v[1]);
    out_.cut_mass = v[2];
    level_ = ExactSums();
  }
  double gap() const { return out_.best_upper - out_.best_lower; }
  // The progress fraction after level t: the depth's share of a finite horizon, or how far the
  // gap has come, on a log scale, from level 0's toward the target.
  double fraction(int t) const {
    double f = horizon_ < kInfiniteHorizon ? static_cast<double>(t) / horizon_ : 0.0;
    const double first = out_.level_upper.front() - out_.level_lower.front(), goal = target_ / 2;
    if (target_ > 0 && first > goal && gap() < first)
      f = std::max(f, std::log(first / std::max(gap(), goal)) / std::log(first / goal));
    return std::clamp(f, 0.0, 1.0);
  }

  // Whether the pass stops after level t (and why, in the outcome).
  bool stop(int t) {
    if (t >= horizon_) return stopped("horizon", true);
    if (target_ > 0 && gap() <= target_ / 2) return stopped("gap");
    if (t >= kMaxHorizon) return stopped("budget");
    const std::size_t n = out_.level_upper.size();
    if (n > static_cast<std::size_t>(kStallLevels)) {
      const std::size_t back = n - 1 - kStallLevels;
      const double before = out_.level_upper[back] - out_.level_lower[back];
      if (!(gap() < 0.99 * before)) return stopped("stalled");
    }
    return false;
  }
  bool stopped(const char* why, bool reached = false) {
    out_.stopped = why;
    out_.reached = reached;
    return true;
  }

  // Over MPI ranks (each holding a share of every level): the sums are totals over the ranks.
  void over_ranks(int channel) { channel_ = channel; }
  // The children kept on every rank together (the same count on each).
  double total_children(double mine) const {
    return channel_ < 0 ? mine : static_cast<double>(ranks::sum(channel_, static_cast<std::uint64_t>(mine)));
  }
  // The run is over: the unexpanded nodes counted over the ranks.
  void finish() {
    if (channel_ >= 0) out_.unexpanded = ranks::sum(channel_, out_.unexpanded);
  }

  // Which nodes of the level just bounded are expanded: not those whose own gap per unit mass is
  // at most a quarter of the target (together at most a quarter of it), and, while their
  // children exceed the budget, not those with the smallest gaps. The number of children kept.
  double choose() {
    const std::size_t n = mass_.size();
    expand_.assign(n, 1);
    double children = 0;
    for (std::size_t i = 0; i < n; ++i) {
      if (target_ > 0 && upper_[i] - lower_[i] <= target_ / 4 * mass_[i]) expand_[i] = 0;
      if (children_[i] == 0) expand_[i] = 0;  // nothing below it
      if (expand_[i]) children += children_[i];
    }
    budget_cut_ = children > budget_;
    if (budget_cut_) {
      std::vector<std::size_t> order(n);
      std::iota(order.begin(), order.end(), std::size_t{0});
      std::stable_sort(order.begin(), order.end(),
                       [&](std::size_t a, std::size_t b) { return upper_[a] - lower_[a] < upper_[b] - lower_[b]; });
      for (std::size_t k = 0; k < n && children > budget_; ++k)
        if (expand_[order[k]]) {
          expand_[order[k]] = 0;
          children -= children_[order[k]];
        }
    }
    children_kept_ = children;
    return children;
  }
  bool expands(std::size_t n) const { return expand_[n] != 0; }
  bool budget_cut() const { return budget_cut_; }  // the last choice left nodes out for the budget
  // The next level had `distinct` beliefs, over the budget: expand fewer (a smaller budget).
  void fewer(std::size_t distinct) { budget_ = 0.9 * children_kept_ * max_beliefs_ / static_cast<double>(distinct); }
  // The next level is built: the unexpanded nodes' bounds and mass join the frozen sums.
  void commit() {
    for (std::size_t i = 0; i < expand_.size(); ++i)
      if (!expand_[i]) {
        frozen_.add(0, lower_[i]);
        frozen_.add(1, upper_[i]);
        frozen_.add(2, mass_[i]);
        ++out_.unexpanded;
      }
  }

  const FrontierPass& outcome() const { return out_; }

 private:
  int horizon_;
  double max_beliefs_, target_ = 0, budget_ = 0, children_kept_ = 0;
  bool at_horizon_ = false, budget_cut_ = false;
  int channel_ = -1;  // over ranks: the pass's channel
  ExactSums frozen_, level_;  // [0] K L (the lower), [1] K U, [2] K (the unexpanded nodes' only)
  std::vector<double> mass_, upper_, lower_;  // the level's nodes: K, K U, K L
  std::vector<std::uint32_t> children_;
  std::vector<char> expand_;
  FrontierPass out_;
};

}  // namespace apx::engine

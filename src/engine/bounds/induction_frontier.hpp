// Bounds mode's frontier parts (BoundsOptions::frontier and genie_leaf; docs/horizon.md): the
// member functions of BeliefInduction that build the levels one by one and bound each from its
// beliefs (frontier.hpp's walk decides which nodes grow and when to stop). Included at the end
// of induction.hpp. Internal to src/engine/bounds/.
#pragma once

namespace apx::engine {

// Bounds at any horizon (BoundsOptions::frontier, frontier.hpp): levels 0, 1, ... built one by
// one while they fit, each bounded from its own beliefs; a policy's rule (its masses) only.
template <Dir D, class Rule>
FrontierPass BeliefInduction<D, Rule>::induce_frontier() {
  static_assert(Rule::carries_masses, "frontier bounds need the nodes' masses");
  // Over MPI ranks every decision to go on is the same on every rank: the level's sums are
  // totals over the ranks, and the time limit is checked between levels, by all of them.
  monitor_.frontier(spread_);
  counts_ = LevelCounts();
  levels_.resize(1);
  Level& root = make_root();
  if (spread_) ranks_->root(root);
  rule().start(root);
  FrontierWalk walk(o_, o_.horizon);
  if (spread_) walk.over_ranks(channel());
  for (int t = 0;; ++t) {
    try {
      bound_level(t, walk);
    } catch (const TimeLimitReached&) {  // in one process
      walk.stopped("time");
      break;
    }
    if (spread_ && o_.max_seconds > 0 && ranks::max(channel(), std::uint64_t{monitor_.seconds() > o_.max_seconds}) > 0) {
      walk.stopped("time");
      break;
    }
    if (walk.stop(t) || !expand_level(t, walk)) break;
    counts_.nodes_per_step.push_back(spread_ ? ranks_->level_nodes(t + 1) : local_.level_nodes(t + 1));
    levels_[t] = Level();
  }
  walk.finish();
  FrontierPass out = walk.outcome();
  out.nodes_per_step = counts_.nodes_per_step;
  return out;
}

// The genie's coefficients e(o | x, a) P(C | x, a), each the exact product rounded with D, by x.
template <Dir D, class Rule>
void BeliefInduction<D, Rule>::genie_table(const Model& m) {
  std::vector<int> cls = o_.future_class;
  if (cls.empty()) {
    cls.resize(N_);
    for (int x = 0; x < N_; ++x) cls[x] = x;
  }
  if (static_cast<int>(cls.size()) != N_) throw std::logic_error("bounds: a future class per state");
  nC_ = *std::max_element(cls.begin(), cls.end()) + 1;
  if (static_cast<double>(nAO_) * nC_ * S_ > 1e8)
    throw WorkRefused("bounds past the horizon keep |A| |O| |classes| |S0| sums per belief: over 1e8 for this model");
  genie_nz_.assign(N_, {});
  const auto exact = sparse_transitions(m, [](const Rational& p) { return p; });
  for (int x = 0; x < N_; ++x)
    for (int a = 0; a < nA_; ++a) {
      std::map<int, Rational> into;  // P(C | x, a) over the classes reached
      for (const auto& [y, p] : exact[m.transition_index(a)][x]) into[cls[y]] += p;
      for (int ob = 0; ob < nO_; ++ob) {
        const Rational& e = m.emission[x][a][ob];
        if (e == 0) continue;
        for (const auto& [c, p] : into)
          genie_nz_[x].emplace_back(static_cast<std::uint32_t>((a * nO_ + ob) * nC_ + c), round_rational(e * p, D));
      }
    }
  w_.assign(static_cast<std::size_t>(nAO_) * nC_ * S_, 0.0);
  w_mark_.assign(static_cast<std::size_t>(nAO_) * nC_, 0);
  genie_action_.assign(nA_, 0.0);
}

template <Dir D, class Rule>
typename BeliefInduction<D, Rule>::NodeBounds BeliefInduction<D, Rule>::node_bounds(const Level& L,
                                                                                  std::size_t n) {
  for (std::uint64_t k = L.start[n]; k < L.start[n + 1]; ++k) touch(L.idx[k], L.val[k]);
  const std::uint32_t q = L.q[n];
  NodeBounds b;
  int choice = 0;
  b.upper = leaf(q, &choice);  // fills u_
  for (int ao = 0; ao < nAO_; ++ao) {
    if (!rule().acts(q, ao / nO_)) continue;
    for (int j = 0; j < S_; ++j)
      if (u_[ao * S_ + j] > 0) {
        ++b.children;
        break;
      }
  }
  b.lower = genie_value(q, &choice);
  clear_f();
  return b;
}

// The genie's bound at f_ (touched_), memory q: combine over a of sum_o sum_C G(w_{a,o,C}).
template <Dir D, class Rule>
double BeliefInduction<D, Rule>::genie_value(std::uint32_t q, int* choice) {
  for (int i : touched_) {
    const int j = i / N_, x = i % N_;
    const double v = f_[i];
    for (const auto& [cell, k] : genie_nz_[x]) {
      if (!w_mark_[cell]) {
        w_mark_[cell] = 1;
        cells_.push_back(cell);
      }
      w_[static_cast<std::size_t>(cell) * S_ + j] += v * k;
    }
  }
  std::fill(genie_action_.begin(), genie_action_.end(), 0.0);
  const LogTable& table = log_table();
  for (std::uint32_t cell : cells_) {
    double* w = &w_[static_cast<std::size_t>(cell) * S_];
    genie_action_[cell / nC_ / nO_] += entropy_mass(w, table);
    std::fill(w, w + S_, 0.0);
    w_mark_[cell] = 0;
  }
  cells_.clear();
  return rule().combine(q, genie_action_, choice);
}

// Level t's bounds into the walk, node by node.
template <Dir D, class Rule>
void BeliefInduction<D, Rule>::bound_level(int t, FrontierWalk& walk) {
  const Level& L = levels_[t];
  walk.begin_level(L.n(), t == o_.horizon);
  for (std::size_t n = 0; n < L.n(); ++n) {
    if ((n & 1023) == 0) monitor_.at(t, 0, L.n(), "bounds");
    const NodeBounds b = node_bounds(L, n);
    walk.add(rule().node_mass(t, n), b.upper, b.lower, b.children);
  }
  walk.end_level();
  if (o_.progress && monitor_.reports()) report_frontier(t, walk);
}
template <Dir D, class Rule>
void BeliefInduction<D, Rule>::report_frontier(int t, const FrontierWalk& walk) const {
  const double unit = o_.log2 ? 1 / std::log(2.0) : 1.0;
  const FrontierPass& p = walk.outcome();
  std::ostringstream line;
  line << "depth " << t << ": [" << std::setprecision(6) << p.best_lower * unit << ", " << p.best_upper * unit << "] "
       << (o_.log2 ? "bits" : "nats") << ", gap " << std::setprecision(2) << walk.gap() * unit;
  o_.progress(walk.fraction(t), line.str());
}

// Level t + 1 from the nodes of level t the walk expands; false (and why, in the walk) when it
// does not fit even with fewer nodes expanded, or nothing is left to expand.
template <Dir D, class Rule>
bool BeliefInduction<D, Rule>::expand_level(int t, FrontierWalk& walk) {
  for (int attempt = 0; attempt < 4; ++attempt) {
    if (walk.total_children(walk.choose()) == 0) return !walk.stopped(walk.budget_cut() ? "budget" : "expanded");
    levels_.resize(static_cast<std::size_t>(t) + 2);
    levels_[t + 1] = Level();
    levels_[t].edge_ao.clear();
    if (spread_) ranks_->ensure_levels(static_cast<std::size_t>(t) + 2);
    frontier_walk_ = &walk;
    bool built = false;
    const char* stop = nullptr;
    try {
      built = spread_ ? build_next(t, false, *ranks_) : build_next(t, false, local_);
    } catch (const TimeLimitReached&) {
      stop = "time";
    } catch (const WorkRefused&) {
      stop = "budget";
    }
    frontier_walk_ = nullptr;
    if (stop) return !walk.stopped(stop);
    if (built) {
      walk.commit();
      return true;
    }
    walk.fewer(distinct_seen_);
  }
  return !walk.stopped("budget");
}

}  // namespace apx::engine

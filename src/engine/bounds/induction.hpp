// Bounds mode's induction over unnormalised beliefs, in one rounding direction: the mathematics
// of a step and the one merge loop. Its parts live beside it: the level store and its
// checkpoints (level_store.hpp), the exchange in one process or over ranks (exchange.hpp),
// progress and guards (monitor.hpp), the long sums (block_sums.hpp), and the two passes around
// it (passes.hpp). Shared by the optimum (../optimum/bounds.cpp: min over actions) and the policy
// evaluation (policy.cpp: the expectation under pi) through a Rule (CRTP), which supplies
//   the step       acts(q, a), next(q, o), combine(q, per_action, choice)
//   what it keeps  keeps_vectors() (every level's vectors), keeps_levels() (every level)
//   its leaves     root_leaf(choice) (horizon 0), leaf_done(q, a, q2, c, w) (each leaf of step
//                  T-1's nodes, with f_, u_ and leaf_action_ as it left them), node_value(q,
//                  choice, v, last_choice) (each node of step T-1, valued)
//   a checkpoint   signature() (what else its state depends on), memory_states(), fields(stream),
//                  state_fits(built) (a restored state is one it can go on from)
// and, when it carries masses along the histories (Rule::carries_masses: the policy's
// gradient, Hessian and posteriors),
//   start(root), member_terms(t, cur, parent, ao, c, sink) (what a member adds to the node it
//   merges into, through sink.add(kind, key, value)), add_term(kind, key, value),
//   node_done(t + 1, into, first, q, last), release(t) (level t's children are built).
//
// Work on unnormalised beliefs F(s0, s_t) = P(s0, s_t, o_{<t} | a_{<t}) and the homogeneous
// extension of the value, W_t(F) = |F| V_t(F / |F|):
//   W_T(F) = min_a sum_o G(u_{a,o}),  u_{a,o}(s0) = sum_x F(s0, x) e(o | x, a),
//   G(u)   = sum_j u_j (log sum_k u_k - log u_j)       (|u| times the entropy of u / |u|)
//   W_t(F) = min_a sum_o W_{t+1}(T^T diag(e_{a,o}) F)
// and, for a policy with memory q (q' = next(q, o)), the same with min_a replaced by
// sum_a pi(a | q) and the node keyed by (q, F).
// G is concave and homogeneous, so superadditive, so nondecreasing on the nonnegative orthant;
// min and sums keep all three properties, so every W_t is nondecreasing. Hence:
//   lower pass: every constant and every operation rounds down, so each stored vector g and scale
//   c satisfy c g <= F for every history merged into the node; merging takes the componentwise
//   minimum (still below each member); the values computed, rounding down, are <= W_t(g).
//   upper pass: the mirror image (round up, merge by maximum).
// No step needs an interval: one rounding mode per pass, set once per thread (RoundingScope),
// and the logarithm is bounded by numbers/directed.hpp's table and series.
// Internal to src/engine/bounds/.
#pragma once
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <iomanip>
#include <limits>
#include <map>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "apx/engine/bounds.hpp"
#include "apx/common/bytes.hpp"
#include "apx/common/error.hpp"
#include "apx/common/hash.hpp"
#include "apx/numbers/directed.hpp"
#include "apx/runtime/ranks.hpp"
#include "block_sums.hpp"
#include "exchange.hpp"
#include "frontier.hpp"
#include "level_store.hpp"
#include "monitor.hpp"

namespace apx::engine {

// The counts a pass reports beside its value.
struct PassResult {
  double value = 0;  // W_0 at the prior, nats
  std::vector<std::uint64_t> nodes_per_step;
  std::uint64_t leaves = 0;
  std::vector<std::uint64_t> exchanged;  // bytes the ranks sent each other per step (0 in one process)
};

template <Dir D, class Rule>
class BeliefInduction {
 public:
  using Level = BeliefLevel;

  // `run`: what a refusal calls this computation, in the words of the command that asked for it
  BeliefInduction(const Model& m, const BoundsOptions& o, bool report, const char* run)
      : m_(m), o_(o), N_(m.n_states()), S_(static_cast<int>(m.initial_support.size())), nA_(m.n_actions()), nO_(m.n_obs()),
        nAO_(nA_ * nO_), spread_(ranks::size() > 1 && o.horizon >= 2), me_(ranks::rank()),
        store_(o.checkpoint, pass_name(), LevelShape{o.horizon, o.merge_bits, N_, S_, nA_, nO_}), levels_(store_.levels),
        monitor_(o, report && ranks::rank() == 0, run), local_(*this) {
    trans_ = sparse_transitions(m, [](const Rational& p) { return round_rational(p, D); });
    emit_.assign(static_cast<std::size_t>(N_) * nAO_, 0.0);
    emit_nz_.resize(N_);
    for (int x = 0; x < N_; ++x) {
      for (int a = 0; a < nA_; ++a)
        for (int ob = 0; ob < nO_; ++ob)
          if (m.emission[x][a][ob] != 0) {
            const double e = round_rational(m.emission[x][a][ob], D);
            emit_[x * nAO_ + a * nO_ + ob] = e;
            emit_nz_[x].emplace_back(a * nO_ + ob, e);
          }
    }
    f_.assign(static_cast<std::size_t>(S_) * N_, 0.0);
    mark_.assign(f_.size(), 0);
    acc_.assign(f_.size(), 0.0);
    acc_mark_.assign(f_.size(), 0);
    u_.assign(static_cast<std::size_t>(nAO_) * S_, 0.0);
    per_action_.assign(nA_, 0.0);
    leaf_action_ = per_action_;
    genie_leaf_ = o.genie_leaf && D == Dir::Down;
    if (o.frontier || genie_leaf_) genie_table(m);
    if (spread_) ranks_.emplace(*this, channel(), static_cast<std::size_t>(o.frontier ? 1 : std::max(o.horizon, 1)));
  }

  // W_0 at the prior (nats), the merged nodes per step, the leaves evaluated and the bytes
  // exchanged.
  PassResult induce() {
    const int T = o_.horizon;
    monitor_.begin(T);
    counts_ = LevelCounts();
    // level 0: the joint prior on the diagonal (s0 = s_0)
    levels_.resize(std::max(T, 1));
    Level& root = make_root();
    if (spread_) ranks_->root(root);
    PassResult res;
    if (T == 0) {
      for (std::size_t i = 0; i < root.idx.size(); ++i) touch(root.idx[i], root.val[i]);
      int choice = 0;
      res.value = leaf(0, &choice);
      rule().root_leaf(choice);
      clear_f();
      res.nodes_per_step = counts_.nodes_per_step;
      res.leaves = 1;
      return res;
    }
    // levels 1 .. T-1; the nodes of level T-1 get their values from their leaves (evaluated on the
    // fly, not merged) as they are made, and their vectors are kept only to extract the policy
    if constexpr (Rule::carries_masses)
      if (root.count == 1) rule().start(root);
    if (T == 1) {
      root.value.assign(1, 0.0);
      root.choice.assign(1, 0);
      root.value[0] = value_from_leaves(root, 0, 0, &root.choice[0]);
    }
    const bool checkpointed = T >= 2 && o_.checkpoint.enabled();
    if (checkpointed && spread_)
      throw InputError("", "{checkpoint}", "per-level checkpoints are not written by a run over several MPI ranks yet",
                       "run over ranks without it, or in one process with it");
    int first = 0;
    if (checkpointed && (first = store_.resume(counts_, rule())) > 0) monitor_.resumed(counts_.level_seconds, counts_.nodes_per_step);
    for (int t = first; t + 1 < T; ++t) {
      const double began = monitor_.seconds();
      const bool last = t + 2 == T;
      spread_ ? build_next(t, last, *ranks_) : build_next(t, last, local_);
      counts_.nodes_per_step.push_back(spread_ ? ranks_->level_nodes(t + 1) : local_.level_nodes(t + 1));
      counts_.level_seconds.push_back(monitor_.seconds() - began);
      if (checkpointed) store_.save(t + 1, counts_, rule());
    }
    spread_ ? backward(*ranks_) : backward(local_);
    res.nodes_per_step = counts_.nodes_per_step;
    res.leaves = spread_ ? ranks_->total_leaves(counts_.leaves) : counts_.leaves;
    if (!spread_) res.value = levels_[0].value[0];
    else res.value = ranks_->root_value(me_ == 0 ? levels_[0].value[0] : 0.0);  // the root is rank 0's
    if (spread_) res.exchanged = ranks_->exchanged();
    return res;
  }

  // Bounds at any horizon (BoundsOptions::frontier, frontier.hpp): levels 0, 1, ... built one by
  // one while they fit, each bounded from its own beliefs; a policy's rule (its masses) only.
  // Defined with the other frontier parts in induction_frontier.hpp.
  FrontierPass induce_frontier();

 protected:
  friend class LocalExchange<BeliefInduction>;
  friend class RankExchange<BeliefInduction>;

  Rule& rule() { return static_cast<Rule&>(*this); }
  const Rule& rule() const { return static_cast<const Rule&>(*this); }
  static const char* pass_name() { return D == Dir::Down ? "lower" : D == Dir::Up ? "upper" : "double"; }
  int channel() const { return D == Dir::Down ? 0 : D == Dir::Up ? 1 : 2; }  // ranks.hpp: one per direction
  bool spread() const { return spread_; }

  // The walks over the levels (the optimum's policy and table) and the count of the last
  // step's distinct beliefs go through the exchange.
  RoutedItems route(int t, const RouteItems& items) { return spread_ ? ranks_->route(t, items) : local_.route(t, items); }
  std::uint64_t distinct_over_ranks(std::vector<std::uint64_t>& keys) {
    return spread_ ? ranks_->distinct(keys) : local_.distinct(keys);
  }

  // W_t = combine over a of sum_o c W_{t+1}(child), from level T - 2 down to 0.
  template <class Exchange>
  void backward(Exchange& ex) {
    for (int t = o_.horizon - 2; t >= 0; --t) {
      Level& cur = levels_[t];
      cur.value.assign(cur.n(), 0.0);
      cur.choice.assign(cur.n(), 0);
      ex.child_values(t);
      for (std::size_t n = 0; n < cur.n(); ++n) {
        std::fill(per_action_.begin(), per_action_.end(), 0.0);
        for (std::size_t e = cur.edge_start[n]; e < cur.edge_start[n + 1]; ++e)
          per_action_[cur.edge_ao[e] / nO_] += cur.edge_scale[e] * ex.child_value(t, e);
        int choice = 0;
        cur.value[n] = rule().combine(cur.q[n], per_action_, &choice);
        cur.choice[n] = static_cast<std::uint8_t>(choice);
      }
      if (!rule().keeps_levels()) levels_[t + 1] = Level();  // release as we go
    }
  }

  void touch(int i, double v) {
    if (!mark_[i]) {
      mark_[i] = 1;
      touched_.push_back(i);
    }
    f_[i] += v;
  }
  void clear_f() {
    for (int i : touched_) {
      f_[i] = 0;
      mark_[i] = 0;
    }
    touched_.clear();
  }

  // f = T^T diag(e_{a,o}) g for node n of level L, over touched_ (sorted); returns sum f (rounded
  // with D), 0 when no mass is left.
  double child(const Level& L, std::size_t n, int ao) {
    const auto& trans = trans_[m_.transition_index(ao / nO_)];
    for (std::uint64_t k = L.start[n]; k < L.start[n + 1]; ++k) {
      const int i = L.idx[k];
      const int j = i / N_, x = i % N_;
      const double ex = emit_[x * nAO_ + ao];
      if (ex == 0) continue;
      const double v = L.val[k] * ex;
      for (const auto& [y, p] : trans[x]) touch(j * N_ + y, v * p);
    }
    std::sort(touched_.begin(), touched_.end());
    double c = 0;
    for (int i : touched_) c += f_[i];
    return c;
  }

  // W_T at f (touched_), memory q: sum_o G(u_{a,o}) per last action (in leaf_action_), combined.
  double leaf(std::uint32_t q, int* choice) {
    if (genie_leaf_) return genie_value(q, choice);
    const LogTable& t = log_table();
    fill_u();
    for (int a = 0; a < nA_; ++a) {
      double sum = 0;
      for (int ob = 0; ob < nO_ && rule().acts(q, a); ++ob) sum += entropy_mass(&u_[(a * nO_ + ob) * S_], t);
      leaf_action_[a] = sum;
    }
    return rule().combine(q, leaf_action_, choice);
  }

  // u_{a,o}(s0) = sum_x f(s0, x) e(o | x, a) for f = f_ over touched_.
  void fill_u() {
    std::fill(u_.begin(), u_.end(), 0.0);
    for (int i : touched_) {
      const int j = i / N_, x = i % N_;
      const double v = f_[i];
      for (const auto& [ao, e] : emit_nz_[x]) u_[ao * S_ + j] += v * e;
    }
  }

  // A node of step T-1: its children are the leaves, W_T(child) evaluated as they arise.
  double value_from_leaves(const Level& L, std::size_t n, std::uint32_t q, std::uint8_t* choice) {
    std::vector<double>& sums = node_sums_;
    std::vector<int>& last_choice = last_choice_;  // the leaf's best action per (a, o)
    sums.assign(nA_, 0.0);
    last_choice.assign(nAO_, -1);
    for (int a = 0; a < nA_; ++a)
      for (int ob = 0; ob < nO_ && rule().acts(q, a); ++ob) {
        const double c = child(L, n, a * nO_ + ob);
        if (c > 0) {
          const std::uint32_t q2 = rule().next(q, ob);
          const double w = leaf(q2, &last_choice[a * nO_ + ob]);
          sums[a] += w;
          ++counts_.leaves;
          rule().leaf_done(q, a, q2, c, w);  // f_, u_ and leaf_action_ as this leaf left them
        }
        clear_f();
      }
    int ch = 0;
    const double v = rule().combine(q, sums, &ch);
    *choice = static_cast<std::uint8_t>(ch);
    rule().node_value(q, ch, v, last_choice);
    return v;
  }

  // The merge key of g = f / c: its entries on a 2^-merge_bits grid.
  std::uint64_t key_hash(double c, std::uint32_t q) {
    std::uint64_t h = hash::combine(hash::kMergeKeySeed, q);
    for (int i : touched_) {
      const long long k = std::llround(std::ldexp(f_[i] / c, o_.merge_bits));
      if (k != 0) h = hash::combine(hash::combine(h, static_cast<std::uint64_t>(i)), static_cast<std::uint64_t>(k));
    }
    return h;
  }

  // Node n of level t's children in (a, o) order: each with mass to make(ao, c, q, hash) while
  // f_ holds it, and its edge recorded (the edges' positions count the level's children).
  template <class Make>
  void node_children(int t, std::size_t n, double children_share, Make&& make) {
    Level& cur = levels_[t];
    if ((n & 1023) == 0) monitor_.at(t, children_share * n / cur.n(), levels_[t].n(), "children");
    for (int ao = 0; ao < nAO_ && (!frontier_walk_ || frontier_walk_->expands(n)); ++ao) {
      if (!rule().acts(cur.q[n], ao / nO_)) continue;
      const double c = child(cur, n, ao);
      if (c > 0) {
        if (cur.edge_ao.size() >= std::numeric_limits<std::uint32_t>::max())
          monitor_.refuse(t + 1, static_cast<double>(cur.edge_ao.size()), false);
        const std::uint32_t q = rule().next(cur.q[n], ao % nO_);
        make(ao, c, q, key_hash(c, q));
        cur.edge_ao.push_back(static_cast<std::uint16_t>(ao));
      }
      clear_f();
    }
    cur.edge_start.push_back(cur.edge_ao.size());
  }

  // Level t + 1 from level t, the one merge loop: every child keyed (by the exchange); the
  // members of a key merged into one node, in rounds of whole nodes. With `last`, each new
  // node's value is computed from its leaves at once.
  // False, with nothing built, when a frontier run's level has more distinct beliefs than the
  // budget (a run to a horizon is refused instead).
  template <class Exchange>
  bool build_next(int t, bool last, Exchange& ex) {
    Level& cur = levels_[t];
    // the share of the step's time spent making children (the last step's merging also
    // evaluates every leaf), for the progress fraction
    const double children_share = last ? 0.05 : 0.25;
    ex.collect(t, children_share);
    std::size_t distinct = 0;
    for (std::size_t i = 0; i < ex.size(); ++i) distinct += i == 0 || !ex.same(i, i - 1);
    const std::size_t most = frontier_walk_ && spread_ ? static_cast<std::size_t>(ranks::max(channel(), distinct)) : distinct;
    if (frontier_walk_ && static_cast<double>(most) > o_.max_beliefs) {  // on every rank alike
      distinct_seen_ = most;
      ex.abandon();
      return false;
    }
    ex.check_distinct(t + 1, distinct);
    const bool keep = start_level(t, last, distinct);
    Level one;  // a streamed node
    for (std::size_t i = 0, g = 0;;) {
      const std::size_t end = ex.fetch(t, i);
      for (; i < end; ++g) {
        if ((g & 1023) == 0) monitor_.at(t, children_share + (1 - children_share) * i / ex.size(), levels_[t].n(), "merging");
        std::size_t stop = i;
        while (stop < end && ex.same(stop, i)) ++stop;
        for (std::size_t k = i; k < stop; ++k) merge_one(k == i, ex.bring(t, k, g));
        std::sort(acc_touched_.begin(), acc_touched_.end());
        make_node(t, last, keep, one, ex.q(i), ex.hash(i));
        i = stop;
      }
      if (!ex.more(i)) break;
    }
    ex.finish(t);
    // the parent level's vectors are no longer needed unless the policy is extracted
    if (!rule().keeps_vectors()) {
      std::vector<std::uint16_t>().swap(cur.idx);
      std::vector<double>().swap(cur.val);
    }
    if constexpr (Rule::carries_masses) rule().release(t);
    return true;
  }

  // One member, f_ / c over touched_ (sorted), into acc_: the first as it is, the others by
  // componentwise minimum (Down) or maximum (Up); Nearest keeps the first.
  void merge_one(bool first, double c) {
    if (first) {
      for (int x : touched_) {
        acc_[x] = f_[x] / c;
        acc_mark_[x] = 1;
        acc_touched_.push_back(x);
      }
    } else if (D == Dir::Down) {
      for (int x : acc_touched_) acc_[x] = mark_[x] ? std::min(acc_[x], f_[x] / c) : 0.0;
    } else if (D == Dir::Up) {
      for (int x : touched_) {
        const double v = f_[x] / c;
        if (!acc_mark_[x]) {
          acc_mark_[x] = 1;
          acc_touched_.push_back(x);
          acc_[x] = v;
        } else {
          acc_[x] = std::max(acc_[x], v);
        }
      }
    }
    clear_f();
  }

  // Level t + 1, about to get `distinct` nodes: its offsets begun, room for the last step's
  // values; whether its nodes keep their vectors (else they are streamed).
  bool start_level(int t, bool last, std::size_t distinct) {
    Level& nxt = levels_[t + 1];
    nxt.start.assign(1, 0);
    if (last) {
      nxt.value.reserve(distinct);
      nxt.choice.reserve(distinct);
    }
    return !last || rule().keeps_vectors();
  }

  // Level t + 1's next node from acc_ (merged, over acc_touched_), memory q: stored (keep) or
  // streamed through `one`; with `last`, its value from its leaves at once.
  void make_node(int t, bool last, bool keep, Level& one, std::uint32_t q, std::uint64_t hash) {
    Level& nxt = levels_[t + 1];
    unit_ = node_unit(t + 1, hash);
    nxt.q.push_back(q);
    Level& into = keep ? nxt : one;
    if (!keep) {
      one.idx.clear();
      one.val.clear();
      one.start.assign(1, 0);
    }
    const std::size_t first = into.start.size() - 1;
    for (int x : acc_touched_) {
      if (acc_[x] != 0) {
        into.idx.push_back(static_cast<std::uint16_t>(x));
        into.val.push_back(acc_[x]);
      }
      acc_[x] = 0;
      acc_mark_[x] = 0;
    }
    acc_touched_.clear();
    into.start.push_back(into.idx.size());
    ++nxt.count;
    if constexpr (Rule::carries_masses) rule().node_done(t + 1, into, first, q, last);
    if (last) {
      std::uint8_t choice = 0;
      nxt.value.push_back(value_from_leaves(into, first, q, &choice));
      nxt.choice.push_back(choice);
    }
  }

  // A member's terms (Rule::member_terms): added at once in one process; over ranks written by
  // the parent's rank as (kind, key, value) records and added by the owner, in the same order.
  struct AddTerms {
    Rule& rule;
    void add(std::uint8_t kind, std::uint32_t key, double v) { rule.add_term(kind, key, v); }
  };
  struct WriteTerms {
    ByteWriter& out;
    void add(std::uint8_t kind, std::uint32_t key, double v) { out.field(kind), out.field(key), out.field(v); }
  };
  void add_member_terms(int t, const Level& cur, std::size_t parent, int ao, double c) {
    if constexpr (Rule::carries_masses) {
      AddTerms add{rule()};
      rule().member_terms(t, cur, parent, ao, c, add);
    }
  }
  void write_member_terms(int t, const Level& cur, std::size_t parent, int ao, double c, ByteWriter& out) {
    if constexpr (Rule::carries_masses) {
      WriteTerms write{out};
      rule().member_terms(t, cur, parent, ao, c, write);
    }
  }
  void read_member_terms(ByteReader& in) {
    constexpr std::size_t kTerm = 1 + sizeof(std::uint32_t) + sizeof(double);
    for (; in.left() >= kTerm;) {
      const auto kind = in.take<std::uint8_t>();
      const auto key = in.take<std::uint32_t>();
      const auto v = in.take<double>();
      if constexpr (Rule::carries_masses) rule().add_term(kind, key, v);
    }
    if (!in.done()) throw std::logic_error("bounds mode over ranks: a member's terms do not fit");
  }

  Level& make_root() {  // level 0: the joint prior on the diagonal (s0 = s_0)
    Level& root = levels_[0];
    root.start = {0};
    for (int j = 0; j < S_; ++j) {
      const int s = m_.initial_support[j];
      root.idx.push_back(static_cast<std::uint16_t>(j * N_ + s));
      root.val.push_back(round_rational(m_.initial[s], D));
    }
    root.start.push_back(root.idx.size());
    counts_.nodes_per_step.push_back(1);
    root.count = 1;
    root.q.assign(1, 0);
    return root;
  }

  // G(u) = sum_j u_j (log sum_k u_k - log u_j) over S_ entries, rounded with D (>= 0 going down).
  double entropy_mass(const double* u, const LogTable& t) const {
    double s = 0;
    for (int j = 0; j < S_; ++j) s += u[j];
    if (s == 0) return 0;
    const double log_s = log_bound<D>(s, t);
    double g = 0;
    for (int j = 0; j < S_; ++j)
      if (u[j] > 0) g += u[j] * (log_s + log_reciprocal_bound<D>(u[j], t));
    return D == Dir::Down && g < 0 ? 0 : g;
  }

  // The genie's coefficients e(o | x, a) P(C | x, a), each the exact product rounded with D, by x.
  void genie_table(const Model& m);
  // Node n of level L: U (H's share to its last observation), L (the genie's) and its children.
  struct NodeBounds {
    double upper = 0, lower = 0;
    std::uint32_t children = 0;
  };
  NodeBounds node_bounds(const Level& L, std::size_t n);
  // The genie's bound at f_ (touched_), memory q: combine over a of sum_o sum_C G(w_{a,o,C}).
  double genie_value(std::uint32_t q, int* choice);
  // Level t's bounds into the walk, node by node (and the progress line).
  void bound_level(int t, FrontierWalk& walk);
  void report_frontier(int t, const FrontierWalk& walk) const;
  // Level t + 1 from the nodes of level t the walk expands; false (and why, in the walk) when it
  // does not fit even with fewer nodes expanded, or nothing is left to expand.
  bool expand_level(int t, FrontierWalk& walk);

  const Model& m_;
  const BoundsOptions& o_;
  int N_, S_, nA_, nO_, nAO_;
  bool spread_;  // the levels are spread over the ranks
  int me_;       // this rank
  LevelStore store_;
  std::vector<Level>& levels_;  // store_'s
  PassMonitor monitor_;
  LevelCounts counts_;
  LocalExchange<BeliefInduction> local_;
  std::optional<RankExchange<BeliefInduction>> ranks_;
  std::uint64_t unit_ = 0;  // the node being made: its unit (BlockSums)
  SparseTransitions<double> trans_;  // [a or 0][x]: (y, P(y | x, a)) rounded with D
  std::vector<double> emit_;
  std::vector<std::vector<std::pair<int, double>>> emit_nz_;
  std::vector<double> f_, acc_, u_;
  std::vector<char> mark_, acc_mark_;
  std::vector<int> touched_, acc_touched_;
  std::vector<double> per_action_, leaf_action_;  // per action: a node's sums; a leaf's sum_o G
  std::vector<double> node_sums_;                 // value_from_leaves' per-action sums (scratch)
  std::vector<int> last_choice_;                  // and the leaves' choices per (a, o)
  // frontier mode: the genie's coefficients [x] -> ((a, o, class) cell, e P rounded), its sums
  // per cell and s0, the cells touched, per-action sums; the walk of the level being expanded
  int nC_ = 0;
  std::vector<std::vector<std::pair<std::uint32_t, double>>> genie_nz_;
  std::vector<double> w_, genie_action_;
  std::vector<char> w_mark_;
  std::vector<std::uint32_t> cells_;
  FrontierWalk* frontier_walk_ = nullptr;
  bool genie_leaf_ = false;  // BoundsOptions::genie_leaf, in the lower pass
  std::size_t distinct_seen_ = 0;
};

}  // namespace apx::engine

#include "induction_frontier.hpp"

// Bounds mode's induction over unnormalised beliefs, in one rounding direction, shared by the
// optimum (bounds_optimum.cpp: min over actions) and the policy evaluation
// (bounds_policy.cpp: the expectation under pi) through a Rule (CRTP), which supplies
//   acts(q, a), next(q, o), combine(q, per_action, choice)  the step of the value,
// and hooks that see the histories as the induction makes them (the policy's gradient and
// posterior masses, the optimum's choices):
//   start(root), root_leaf(choice), member(t, cur, parent, ao, c), node_done(t + 1, into, first, q, last),
//   leaf_done(q, a, q2, c, w), node_value(q, choice, v, last_choice), release(t)
//   keeps_vectors(), keeps_levels(), forward_done(nodes_per_step),
// over MPI ranks, member() in two halves: member_out(t, cur, parent, ao, c, bytes) on the
// parent's rank writes what member() would add, member_in(begin, end) on the owner adds it,
// and BlockSums::sums(channel, spread()) reduces the rule's sums over the ranks,
// and, for per-level checkpoints (LevelCheckpoint), what its state is between two levels:
//   signature() (what else the state depends on), memory_states(), fields(stream) (its state,
//   written and read alike), state_fits(built) (a restored state is one it can go on from).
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
// Internal to src/engine/.
#pragma once
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdint>
#include <cstring>
#include <exception>
#include <limits>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "apx/numbers/thread_caches.hpp"
#include "apx/bounds.hpp"
#include "apx/error.hpp"
#include "apx/hash.hpp"
#include "apx/numbers/directed.hpp"
#include "apx/projection.hpp"
#include "apx/ranks.hpp"
#include "exact_sums.hpp"
#include "level_file.hpp"

namespace apx::engine {

// Directed rounding makes every addition's error one-sided, so a long sum drifts: terms go into an
// extended-precision block, and the block into an exact total (exact_sums.hpp) every 4096 nodes
// and whenever the nodes pass into another unit, a level's hash bucket (kBuckets): MPI ranks own
// whole buckets, so no block straddles two ranks, and the blocks, hence the totals, are the same
// for every number of ranks. The totals are rounded once, in the pass's direction.
constexpr int kBucketBits = 6;
constexpr std::uint64_t kBuckets = std::uint64_t{1} << kBucketBits;
// the unit of a node of level t with merge-key hash h (the root: 0)
inline std::uint64_t node_unit(int t, std::uint64_t h) { return static_cast<std::uint64_t>(t) * kBuckets + (h >> (64 - kBucketBits)); }
struct BlockSums {
  std::vector<long double> block;
  ExactSums total;
  std::uint64_t nodes = 0, unit = 0;    // nodes so far in the unit
  void resize(std::size_t n) {
    block.assign(n, 0.0L);
    total.resize(n);
    nodes = unit = 0;
  }
  std::size_t size() const { return block.size(); }
  void add(std::size_t i, double v) { block[i] += static_cast<long double>(v); }
  void enter(std::uint64_t u) {  // the next node's unit
    if (u == unit) return;
    flush();
    unit = u;
    nodes = 0;
  }
  void end_node() {
    if (++nodes % 4096 == 0) flush();
  }
  void flush() {
    for (std::size_t i = 0; i < block.size(); ++i)
      if (block[i] != 0) {
        total.add(i, block[i]);
        block[i] = 0;
      }
  }
  // a checkpoint's copy, bit for bit (the block's long doubles too), through a LevelFileWriter
  // or LevelFileReader; a restored one fits when it has the size it was made with
  template <class Stream>
  void fields(Stream& s) {
    std::vector<std::uint64_t> words;
    if constexpr (!Stream::reading) words = total.packed();
    s.field(block), s.field(words), s.field(nodes), s.field(unit);
    if constexpr (Stream::reading) restored_ = total.unpack(words, block.size());
  }
  bool fits(std::size_t n) const { return restored_ && block.size() == n && total.size() == n; }
  // Each total, over all ranks (collective on the channel), rounded with the FPU's direction;
  // over_ranks: each rank holds a share of the terms (a spread induction), else all of them.
  std::vector<double> sums(int channel, bool over_ranks) {
    flush();
    if (!over_ranks) return total.rounded();
    ranks::Bytes mine;
    const std::vector<std::uint64_t> words = total.packed();
    mine.resize(words.size() * sizeof(std::uint64_t));
    if (!words.empty()) std::memcpy(mine.data(), words.data(), mine.size());
    ranks::Bytes result;
    const std::vector<ranks::Bytes> all = ranks::gather(channel, mine);
    if (ranks::rank() == 0) {
      ExactSums sum;
      sum.resize(size());
      for (const ranks::Bytes& b : all) {  // in rank order (exact: any order would do)
        std::vector<std::uint64_t> w(b.size() / sizeof(std::uint64_t));
        if (!w.empty()) std::memcpy(w.data(), b.data(), b.size());
        ExactSums part;
        if (!part.unpack(w, size())) throw std::logic_error("bounds mode over ranks: a rank's sums do not fit");
        sum.add(part);
      }
      const std::vector<double> r = sum.rounded();
      result.resize(r.size() * sizeof(double));
      if (!r.empty()) std::memcpy(result.data(), r.data(), result.size());
    }
    ranks::broadcast(channel, result);
    std::vector<double> out(result.size() / sizeof(double));
    if (!out.empty()) std::memcpy(out.data(), result.data(), result.size());
    return out;
  }

 private:
  bool restored_ = true;
};

// The beliefs of one step: node n's entries, its children's edges, values and choices.
struct BeliefLevel {
  std::vector<std::uint64_t> start;  // node n's entries: [start[n], start[n + 1])
  std::vector<std::uint16_t> idx;    // j * N + x
  std::vector<double> val;
  std::vector<std::uint64_t> edge_start;  // node n's children: [edge_start[n], edge_start[n + 1]), in (a, o) order
  std::vector<std::uint16_t> edge_ao;
  std::vector<std::uint32_t> edge_child;
  std::vector<double> edge_scale;  // c with c g_child bounding the child's vector
  std::vector<double> value;
  std::vector<std::uint8_t> choice;
  std::vector<std::uint32_t> q;  // memory state (0 for the optimum)
  std::size_t count = 0;
  std::size_t n() const { return count; }
  // a checkpoint's copy (LevelFileWriter or LevelFileReader)
  template <class Stream>
  void fields(Stream& s) {
    s.field(count), s.field(start), s.field(idx), s.field(val), s.field(q);
    s.field(edge_start), s.field(edge_ao), s.field(edge_child), s.field(edge_scale);
    s.field(value), s.field(choice);
  }
};

// Whether `start` holds the offsets of n nodes into an array of `size`: n + 1 of them, from 0 to
// size, in order (a restored checkpoint's levels and masses).
inline bool offsets_fit(const std::vector<std::uint64_t>& start, std::size_t n, std::size_t size) {
  if (start.size() != n + 1 || start[0] != 0 || start[n] != size) return false;
  for (std::size_t k = 0; k < n; ++k)
    if (start[k] > start[k + 1]) return false;
  return true;
}

template <Dir D, class Rule>
class BeliefInduction {
 public:
  using Level = BeliefLevel;

  BeliefInduction(const Model& m, const BoundsOptions& o, bool report)
      : m_(m), o_(o), report_(report && ranks::rank() == 0), N_(m.n_states()), S_(static_cast<int>(m.initial_support.size())),
        nA_(m.n_actions()), nO_(m.n_obs()), nAO_(nA_ * nO_), R_(ranks::size()), me_(ranks::rank()),
        spread_(R_ > 1 && o.horizon >= 2) {
    // one matrix in the paper's class, one per action in a general model
    trans_.assign(m.n_transition_matrices(), std::vector<std::vector<std::pair<int, double>>>(N_));
    for (int a = 0; a < m.n_transition_matrices(); ++a)
      for (int x = 0; x < N_; ++x)
        for (int y = 0; y < N_; ++y) {
          const Rational& p = m.transition_of(a)[x][y];
          if (p != 0) trans_[a][x].emplace_back(y, round_rational(p, D));
        }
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
    if (spread_ && static_cast<std::uint64_t>(R_) > kBuckets)
      throw WorkRefused("bounds mode spreads each level over at most " + std::to_string(kBuckets) + " MPI ranks (its hash buckets), not " +
                        std::to_string(R_) + "; run with fewer ranks (more memory each)");
  }

  // W_0 at the prior (nats), the merged nodes per step and the leaves evaluated.
  double induce(std::vector<std::uint64_t>& nodes_per_step, std::uint64_t& leaves) {
    const int T = o_.horizon;
    start_ = std::chrono::steady_clock::now();
    steps_ = LevelProjection(std::max(1, T - 1));
    // level 0: the joint prior on the diagonal (s0 = s_0)
    levels_.resize(std::max(T, 1));
    Level& root = levels_[0];
    root.start = {0};
    for (int j = 0; j < S_; ++j) {
      const int s = m_.initial_support[j];
      root.idx.push_back(static_cast<std::uint16_t>(j * N_ + s));
      root.val.push_back(round_rational(m_.initial[s], D));
    }
    root.start.push_back(root.idx.size());
    nodes_per_step.push_back(1);
    root.count = 1;
    root.q.assign(1, 0);
    if (spread_) {  // the root is rank 0's
      first_.assign(levels_.size(), std::vector<std::uint64_t>());
      first_[0].assign(R_ + 1, 1);
      first_[0][0] = 0;
      if (me_ != 0) {
        root = Level();
        root.start.assign(1, 0);
      }
    }
    if (T == 0) {
      for (std::size_t i = 0; i < root.idx.size(); ++i) touch(root.idx[i], root.val[i]);
      int choice = 0;
      const double value = leaf(0, &choice);
      rule().root_leaf(choice);
      clear_f();
      leaves = 1;
      return value;
    }
    // levels 1 .. T-1; the nodes of level T-1 get their values from their leaves (evaluated on the
    // fly, not merged) as they are made, and their vectors are kept only to extract the policy
    if (root.count == 1) rule().start(root);
    if (T == 1) {
      root.value.assign(1, 0.0);
      root.choice.assign(1, 0);
      root.value[0] = value_from_leaves(root, 0, 0, &root.choice[0], leaves);
    }
    const bool checkpointed = T >= 2 && o_.checkpoint.enabled();
    if (checkpointed && spread_)
      throw InputError("", "{checkpoint}", "per-level checkpoints are not written by a run over several MPI ranks yet",
                       "run over ranks without it, or in one process with it");
    const int first = checkpointed ? resume_levels(nodes_per_step, leaves) : 0;
    for (int t = first; t + 1 < T; ++t) {
      const double began = seconds();
      if (spread_)
        build_next_spread(t, t + 2 == T, leaves);
      else
        build_next(t, t + 2 == T, leaves);
      nodes_per_step.push_back(spread_ ? first_[t + 1][R_] : levels_[t + 1].n());
      level_seconds_.push_back(seconds() - began);
      if (checkpointed) save_levels(t + 1, nodes_per_step, leaves);
    }
    if (spread_) leaves = ranks::sum(channel(), leaves);
    rule().forward_done(nodes_per_step);
    backward();
    if (!spread_) return levels_[0].value[0];
    ranks::Bytes root_value(sizeof(double));  // rank 0's
    if (me_ == 0) std::memcpy(root_value.data(), &levels_[0].value[0], sizeof(double));
    ranks::broadcast(channel(), root_value);
    double value = 0;
    std::memcpy(&value, root_value.data(), sizeof(double));
    return value;
  }

  // Bytes the ranks sent each other per step (0 in one process), all ranks together.
  const std::vector<std::uint64_t>& exchanged_per_step() const { return exchanged_; }

 protected:
  Rule& rule() { return static_cast<Rule&>(*this); }

  // Per-level checkpoints (LevelCheckpoint): the pass's file, and the header that must match.
  static const char* pass_name() { return D == Dir::Down ? "lower" : D == Dir::Up ? "upper" : "double"; }
  std::string pass_file() const { return o_.checkpoint.file + "." + pass_name(); }
  std::string checkpoint_header() const {
    std::ostringstream h;
    h << "tag " << o_.checkpoint.tag << ", " << pass_name() << " pass, horizon " << o_.horizon << ", merge bits "
      << o_.merge_bits << ", " << N_ << " states, " << S_ << " initial, " << nA_ << " actions, " << nO_
      << " observations, " << rule().signature();
    return h.str();
  }

  // After level `built`: every level so far (the parents' edges, the newest level's vectors),
  // the counts, the levels' times (the projection's) and the rule's state.
  void save_levels(int built, const std::vector<std::uint64_t>& nodes_per_step, std::uint64_t leaves) {
    LevelFileWriter w(pass_file(), checkpoint_header());
    w.field(built), w.field(nodes_per_step), w.field(leaves), w.field(level_seconds_);
    for (int t = 0; t <= built; ++t) levels_[t].fields(w);
    rule().fields(w);
    w.commit();
    if (o_.checkpoint.on_saved) o_.checkpoint.on_saved(pass_name(), built, o_.horizon - 1);
  }

  // The level to build next: 0 without --resume (the pass's old file removed) or without a
  // file, else the one after the level its file records, with that state restored. A file
  // whose arrays do not fit together (damaged past its checksum) is refused before use.
  int resume_levels(std::vector<std::uint64_t>& nodes_per_step, std::uint64_t& leaves) {
    if (!o_.checkpoint.resume) {
      std::remove(pass_file().c_str());
      return 0;
    }
    LevelFileReader r(pass_file());
    if (!r.exists()) return 0;
    r.expect(checkpoint_header(), "inputs or options");
    int built = 0;
    r.field(built);
    if (built < 1 || built > o_.horizon - 1) r.damaged("its level is out of range");
    r.field(nodes_per_step), r.field(leaves), r.field(level_seconds_);
    if (nodes_per_step.size() != static_cast<std::size_t>(built) + 1 || level_seconds_.size() != static_cast<std::size_t>(built))
      r.damaged("its counts do not match its level");
    levels_.assign(levels_.size(), Level());
    for (int t = 0; t <= built; ++t) levels_[t].fields(r);
    rule().fields(r);
    r.finish();
    for (int t = 0; t <= built; ++t)
      if (!level_fits(t, built)) r.damaged("level " + std::to_string(t) + "'s arrays do not fit together");
    if (!rule().state_fits(built)) r.damaged("the rule's state does not fit its levels");
    for (int t = 0; t < built; ++t) steps_.level_done(level_seconds_[t], static_cast<double>(levels_[t + 1].n()));
    step_start_ = seconds();
    return built;
  }

  // Whether level t of a restored state is one the induction can go on from: offsets in order
  // and in range, indices within the belief pairs, actions, observations, memory states and the
  // next level; the parents' edges, and the newest level's vectors (values, if it is the last).
  bool level_fits(int t, int built) const {
    const Level& L = levels_[t];
    const std::size_t n = L.count;
    if (L.q.size() != n) return false;
    for (std::uint32_t q : L.q)
      if (q >= rule().memory_states()) return false;
    const bool last = built == o_.horizon - 1;
    if (t == built ? !last || rule().keeps_vectors() : rule().keeps_vectors()) {  // else released (or streamed)
      if (!offsets_fit(L.start, n, L.idx.size()) || L.val.size() != L.idx.size()) return false;
      for (std::uint16_t i : L.idx)
        if (i >= S_ * N_) return false;
    }
    if (t < built) {
      const std::size_t e = L.edge_ao.size();
      if (!offsets_fit(L.edge_start, n, e) || L.edge_child.size() != e || L.edge_scale.size() != e) return false;
      for (std::size_t k = 0; k < e; ++k)
        if (L.edge_ao[k] >= nAO_ || L.edge_child[k] >= levels_[t + 1].count) return false;
    } else if (!L.edge_start.empty() || !L.edge_ao.empty()) {
      return false;
    }
    const std::size_t values = t == built && last ? n : 0;
    if (L.value.size() != values || L.choice.size() != values) return false;
    for (std::uint8_t c : L.choice)
      if (c >= nA_) return false;
    return true;
  }
  const Rule& rule() const { return static_cast<const Rule&>(*this); }

  // W_t = combine over a of sum_o c W_{t+1}(child), from level T - 2 down to 0.
  void backward() {
    for (int t = o_.horizon - 2; t >= 0; --t) {
      Level& cur = levels_[t];
      const Level& nxt = levels_[t + 1];
      cur.value.assign(cur.n(), 0.0);
      cur.choice.assign(cur.n(), 0);
      std::vector<double> child_value;  // over ranks: the edges' children's values, fetched
      if (spread_) child_values_spread(t, child_value);
      for (std::size_t n = 0; n < cur.n(); ++n) {
        std::fill(per_action_.begin(), per_action_.end(), 0.0);
        for (std::size_t e = cur.edge_start[n]; e < cur.edge_start[n + 1]; ++e)
          per_action_[cur.edge_ao[e] / nO_] += cur.edge_scale[e] * (spread_ ? child_value[e] : nxt.value[cur.edge_child[e]]);
        int choice = 0;
        cur.value[n] = rule().combine(cur.q[n], per_action_, &choice);
        cur.choice[n] = static_cast<std::uint8_t>(choice);
      }
      if (!rule().keeps_levels()) levels_[t + 1] = Level();  // release as we go
    }
  }

  // Progress and the time guard of step t + 1, `within` (0..1) of it done: the fraction and
  // the projection come from the steps' growth (projection.hpp), not from the step count.
  void progress(int t, double within, const std::string& stage) {
    if (!report_) return;
    if (steps_.levels_done() < t) {  // step t finished: record it
      const double now = seconds();
      steps_.level_done(now - step_start_, static_cast<double>(levels_[t].n()));
      step_start_ = now;
    }
    const double in_step = seconds() - step_start_;
    if (o_.progress) o_.progress(steps_.fraction(within, in_step), stage);
    if (o_.max_seconds > 0 && seconds() > o_.max_seconds)
      throw TimeLimitReached(time_limit_message("bounds mode", o_.horizon, seconds(), o_.max_seconds));
  }
  double seconds() const { return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count(); }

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
    const LogTable& t = log_table();
    fill_u();
    for (int a = 0; a < nA_; ++a) {
      double sum = 0;
      for (int ob = 0; ob < nO_ && rule().acts(q, a); ++ob) {
        const double* u = &u_[(a * nO_ + ob) * S_];
        double s = 0;
        for (int j = 0; j < S_; ++j) s += u[j];
        if (s == 0) continue;
        const double log_s = log_bound<D>(s, t);
        double g = 0;
        for (int j = 0; j < S_; ++j)
          if (u[j] > 0) g += u[j] * (log_s + log_reciprocal_bound<D>(u[j], t));
        if (D == Dir::Down && g < 0) g = 0;  // G >= 0
        sum += g;
      }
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
  double value_from_leaves(const Level& L, std::size_t n, std::uint32_t q, std::uint8_t* choice, std::uint64_t& leaves) {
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
          ++leaves;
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

  // A child of level t: its merge key, where it sits among the edges, its parent and memory.
  struct Tuple {
    std::uint64_t hash;
    std::uint32_t pos;  // edge position, parent-major in (a, o) order
    std::uint32_t parent;
    std::uint32_t q;    // the child's memory state
  };

  // Node n of level t's children in (a, o) order: each with mass to make(ao, c, q, hash) while
  // f_ holds it, and its edge recorded (the edges' positions count the level's children).
  template <class Make>
  void node_children(int t, std::size_t n, double children_share, Make&& make) {
    Level& cur = levels_[t];
    if ((n & 1023) == 0) {
      throw_if_interrupted();
      progress(t, children_share * n / cur.n(), "step " + std::to_string(t + 1) + ": children");
    }
    for (int ao = 0; ao < nAO_; ++ao) {
      if (!rule().acts(cur.q[n], ao / nO_)) continue;
      const double c = child(cur, n, ao);
      if (c > 0) {
        if (cur.edge_ao.size() >= std::numeric_limits<std::uint32_t>::max()) refuse(t + 1, static_cast<double>(cur.edge_ao.size()));
        const std::uint32_t q = rule().next(cur.q[n], ao % nO_);
        make(ao, c, q, key_hash(c, q));
        cur.edge_ao.push_back(static_cast<std::uint16_t>(ao));
      }
      clear_f();
    }
    cur.edge_start.push_back(cur.edge_ao.size());
  }

  // Every child of level t, keyed (cur's edges recorded in (a, o) order).
  std::vector<Tuple> children_of(int t, double children_share) {
    Level& cur = levels_[t];
    std::vector<Tuple> tuples;
    cur.edge_start.assign(1, 0);
    for (std::size_t n = 0; n < cur.n(); ++n)
      node_children(t, n, children_share, [&](int, double, std::uint32_t q, std::uint64_t h) {
        tuples.push_back({h, static_cast<std::uint32_t>(tuples.size()), static_cast<std::uint32_t>(n), q});
      });
    // one node per (hash, memory state): a hash collision only merges more (still sound), but
    // distinct memory states must never share a node
    std::sort(tuples.begin(), tuples.end(), [](const Tuple& a, const Tuple& b) {
      return a.hash != b.hash ? a.hash < b.hash : a.q != b.q ? a.q < b.q : a.pos < b.pos;
    });
    return tuples;
  }

  // The members [i, end) of one key merged into acc_ (over acc_touched_, sorted); each member's
  // edge points at node g.
  void merge_members(int t, const std::vector<Tuple>& tuples, std::size_t i, std::size_t end, std::size_t g) {
    Level& cur = levels_[t];
    for (std::size_t k = i; k < end; ++k) {
      const Tuple& tu = tuples[k];
      const double c = child(cur, tu.parent, cur.edge_ao[tu.pos]);
      cur.edge_child[tu.pos] = static_cast<std::uint32_t>(g);
      cur.edge_scale[tu.pos] = c;
      rule().member(t, cur, tu.parent, cur.edge_ao[tu.pos], c);
      merge_one(k == i, c);
    }
    std::sort(acc_touched_.begin(), acc_touched_.end());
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

  // Level t + 1 from level t: every child, keyed; members of a key merged into one node. With
  // `last`, each new node's value is computed from its leaves at once.
  void build_next(int t, bool last, std::uint64_t& leaves) {
    Level& cur = levels_[t];
    // the share of the step's time spent making children (the last step's merging also
    // evaluates every leaf), for the progress fraction
    const double children_share = last ? 0.05 : 0.25;
    const std::vector<Tuple> tuples = children_of(t, children_share);
    auto same = [&](std::size_t i, std::size_t k) { return tuples[i].hash == tuples[k].hash && tuples[i].q == tuples[k].q; };
    std::size_t distinct = 0;
    for (std::size_t i = 0; i < tuples.size(); ++i) distinct += i == 0 || !same(i, i - 1);
    if (static_cast<double>(distinct) > o_.max_beliefs) refuse(t + 1, static_cast<double>(distinct));
    cur.edge_child.assign(tuples.size(), 0);
    cur.edge_scale.assign(tuples.size(), 0.0);
    const bool keep = start_level(t, last, distinct);
    Level one;  // a streamed node
    for (std::size_t i = 0, g = 0; i < tuples.size(); ++g) {
      if ((g & 1023) == 0) {
        throw_if_interrupted();
        progress(t, children_share + (1 - children_share) * i / tuples.size(), "step " + std::to_string(t + 1) + ": merging");
      }
      std::size_t end = i;
      while (end < tuples.size() && same(end, i)) ++end;
      merge_members(t, tuples, i, end, g);
      make_node(t, last, keep, one, tuples[i].q, tuples[i].hash, leaves);
      i = end;
    }
    // the parent level's vectors are no longer needed unless the policy is extracted
    if (!rule().keeps_vectors()) {
      std::vector<std::uint16_t>().swap(cur.idx);
      std::vector<double>().swap(cur.val);
    }
    rule().release(t);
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
  void make_node(int t, bool last, bool keep, Level& one, std::uint32_t q, std::uint64_t hash, std::uint64_t& leaves) {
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
    rule().node_done(t + 1, into, first, q, last);
    if (last) {
      std::uint8_t choice = 0;
      nxt.value.push_back(value_from_leaves(into, first, q, &choice, leaves));
      nxt.choice.push_back(choice);
    }
  }

  // ---- Over MPI ranks (ranks.hpp). Each level is the ranks' shares concatenated in rank order,
  // one process's level in its order: a node belongs to the owner of its merge key's hash, and
  // one process orders nodes by that hash. first_[t][r] is rank r's first node's global index at
  // level t; edge_child holds global indices. A child is made by its parent's rank and sent to
  // its owner with its vector already divided by its scale (the same bits the owner's division
  // would give; build_next_spread), which merges it with the same operations in the same order as one process:
  // members sorted by (hash, memory state, parent rank, edge position) are one process's
  // (hash, memory state, edge position).
  int channel() const { return D == Dir::Down ? 0 : D == Dir::Up ? 1 : 2; }
  // the rank that owns a merge key's hash: its bucket's, buckets split into R_ contiguous runs, so
  // that the ranks' nodes in rank order are in hash order and each rank holds whole buckets
  int owner_of(std::uint64_t h) const { return static_cast<int>(((h >> (64 - kBucketBits)) * static_cast<std::uint64_t>(R_)) >> kBucketBits); }
  static constexpr std::size_t kBatchBytes = std::size_t{64} << 20;  // children sent per exchange, per rank
  template <class T>
  static void put(ranks::Bytes& b, const T& v) {
    const auto* p = reinterpret_cast<const unsigned char*>(&v);
    b.insert(b.end(), p, p + sizeof(T));
  }
  template <class T>
  static T take(const unsigned char*& p) {
    T v;
    std::memcpy(&v, p, sizeof(T));
    p += sizeof(T);
    return v;
  }

  // A child's key at its owner, and whence it came: the parent's rank, the edge's position
  // there, its arrival among that rank's.
  struct Arrival {
    std::uint64_t hash;
    std::uint32_t q, src, pos, nth;
  };
  static constexpr std::size_t kMembersPerRound = std::size_t{1} << 14;  // vectors fetched per round, per rank

  // build_next over ranks, in two phases, so that no rank holds more than a round's vectors
  // beyond its share of the level (one process holds one child's at a time): every child's key
  // goes to its owner in batches of parents; then, in rounds of whole nodes, each owner asks the
  // parents' ranks for its next members' vectors (and the rule's terms), which they make again
  // as one process does when it merges, and merges them. The nodes' global indices go back to
  // their parents' edges.
  void build_next_spread(int t, bool last, std::uint64_t& leaves) {
    Level& cur = levels_[t];
    Level& nxt = levels_[t + 1];
    const double children_share = last ? 0.05 : 0.25;
    const std::uint64_t sent_before = ranks::bytes_sent(channel());
    std::vector<ranks::Bytes> out(R_), in(R_);
    std::vector<std::uint32_t> dest, parent;  // per edge: the child's owner, the parent node
    cur.edge_start.assign(1, 0);
    cur.edge_scale.clear();
    for (std::size_t n = 0;;) {
      for (std::size_t batch = 0; n < cur.n() && batch < kBatchBytes; ++n)
        node_children(t, n, children_share, [&](int, double c, std::uint32_t q, std::uint64_t h) {
          const int r = owner_of(h);
          put(out[r], h), put(out[r], static_cast<std::uint32_t>(dest.size())), put(out[r], q);
          batch += sizeof h + 2 * sizeof q;
          dest.push_back(static_cast<std::uint32_t>(r));
          parent.push_back(static_cast<std::uint32_t>(n));
          cur.edge_scale.push_back(c);
        });
      std::vector<ranks::Bytes> got = ranks::all_to_all(channel(), out);
      for (int r = 0; r < R_; ++r) in[r].insert(in[r].end(), got[r].begin(), got[r].end());
      if (!ranks::any(channel(), n < cur.n())) break;
    }
    std::vector<Arrival> arrivals;
    std::vector<std::vector<std::uint32_t>> node_of(R_);  // per parent rank, per arrival: the node
    for (int r = 0; r < R_; ++r) {
      std::uint32_t nth = 0;
      for (const unsigned char* p = in[r].data(); p < in[r].data() + in[r].size();) {
        Arrival a{};
        a.hash = take<std::uint64_t>(p), a.pos = take<std::uint32_t>(p), a.q = take<std::uint32_t>(p);
        a.src = static_cast<std::uint32_t>(r), a.nth = nth++;
        arrivals.push_back(a);
      }
      node_of[r].resize(nth);
      ranks::Bytes().swap(in[r]);
    }
    std::sort(arrivals.begin(), arrivals.end(), [](const Arrival& a, const Arrival& b) {
      return a.hash != b.hash ? a.hash < b.hash : a.q != b.q ? a.q < b.q : a.src != b.src ? a.src < b.src : a.pos < b.pos;
    });
    auto same = [&](std::size_t i, std::size_t k) { return arrivals[i].hash == arrivals[k].hash && arrivals[i].q == arrivals[k].q; };
    std::size_t distinct = 0;
    for (std::size_t i = 0; i < arrivals.size(); ++i) distinct += i == 0 || !same(i, i - 1);
    const std::uint64_t most = ranks::max(channel(), static_cast<std::uint64_t>(distinct));
    if (static_cast<double>(most) > o_.max_beliefs) refuse(t + 1, static_cast<double>(most), true);
    cur.edge_child.assign(dest.size(), 0);
    const bool keep = start_level(t, last, distinct);
    Level one;  // a streamed node
    for (std::size_t i = 0, g = 0;;) {
      // this round's members: about kMembersPerRound, whole nodes
      std::size_t end = std::min(arrivals.size(), i + kMembersPerRound);
      while (end < arrivals.size() && end > i && same(end, end - 1)) ++end;
      std::vector<ranks::Bytes> ask(R_);
      for (std::size_t k = i; k < end; ++k) put(ask[arrivals[k].src], arrivals[k].pos);
      const std::vector<ranks::Bytes> asked = ranks::all_to_all(channel(), ask);
      std::vector<ranks::Bytes> answer(R_);  // per asked edge: the child's vector divided by its scale, the rule's terms
      for (int r = 0; r < R_; ++r)
        for (const unsigned char* p = asked[r].data(); p < asked[r].data() + asked[r].size();) {
          const auto e = take<std::uint32_t>(p);
          if (e >= dest.size()) throw std::logic_error("bounds mode over ranks: a child asked of an edge not made");
          const double c = child(cur, parent[e], cur.edge_ao[e]);
          ranks::Bytes& b = answer[r];
          put(b, static_cast<std::uint16_t>(touched_.size()));
          for (int x : touched_) put(b, static_cast<std::uint16_t>(x));
          for (int x : touched_) put(b, f_[x] / c);
          const std::size_t length_at = b.size();
          put(b, std::uint32_t{0});
          rule().member_out(t, cur, parent[e], cur.edge_ao[e], c, b);
          const auto length = static_cast<std::uint32_t>(b.size() - length_at - sizeof(std::uint32_t));
          std::memcpy(b.data() + length_at, &length, sizeof length);
          clear_f();
        }
      const std::vector<ranks::Bytes> answers = ranks::all_to_all(channel(), answer);
      std::vector<const unsigned char*> at(R_);
      for (int r = 0; r < R_; ++r) at[r] = answers[r].data();
      for (; i < end; ++g) {
        if ((g & 1023) == 0) {
          throw_if_interrupted();
          progress(t, children_share + (1 - children_share) * i / arrivals.size(), "step " + std::to_string(t + 1) + ": merging");
        }
        std::size_t stop = i;
        while (stop < end && same(stop, i)) ++stop;
        for (std::size_t k = i; k < stop; ++k) {
          const Arrival& a = arrivals[k];
          const unsigned char*& p = at[a.src];
          const std::uint16_t nnz = take<std::uint16_t>(p);
          const unsigned char* vals = p + nnz * sizeof(std::uint16_t);
          for (std::uint16_t j = 0; j < nnz; ++j) {
            const auto x = take<std::uint16_t>(p);
            touch(x, take<double>(vals));
          }
          const auto length = take<std::uint32_t>(vals);
          rule().member_in(vals, vals + length);  // as member() would have, in the same order
          p = vals + length;
          node_of[a.src][a.nth] = static_cast<std::uint32_t>(g);
          merge_one(k == i, 1.0);  // the vector came divided
        }
        std::sort(acc_touched_.begin(), acc_touched_.end());
        make_node(t, last, keep, one, arrivals[i].q, arrivals[i].hash, leaves);
        i = stop;
      }
      if (!ranks::any(channel(), i < arrivals.size())) break;
    }
    std::vector<Arrival>().swap(arrivals);
    // level t + 1's global indices, sent back to each child's parent in the order it came
    const std::vector<std::uint64_t> counts = ranks::all_gather(channel(), nxt.count);
    std::vector<std::uint64_t>& first = first_[t + 1];
    first.assign(R_ + 1, 0);
    for (int r = 0; r < R_; ++r) first[r + 1] = first[r] + counts[r];
    if (first[R_] > std::numeric_limits<std::uint32_t>::max()) refuse(t + 1, static_cast<double>(first[R_]));
    std::vector<ranks::Bytes> back(R_);
    for (int r = 0; r < R_; ++r)
      for (std::uint32_t local : node_of[r]) put(back[r], static_cast<std::uint32_t>(first[me_] + local));
    std::vector<ranks::Bytes> index = ranks::all_to_all(channel(), back);
    std::vector<const unsigned char*> at(R_);
    for (int r = 0; r < R_; ++r) at[r] = index[r].data();
    for (std::size_t e = 0; e < dest.size(); ++e) cur.edge_child[e] = take<std::uint32_t>(at[dest[e]]);
    exchanged_.push_back(ranks::sum(channel(), ranks::bytes_sent(channel()) - sent_before));
    if (!rule().keeps_vectors()) {
      std::vector<std::uint16_t>().swap(cur.idx);
      std::vector<double>().swap(cur.val);
    }
    rule().release(t);
  }

  // The values of level t's edges' children (level t + 1's, computed), from their owners: each
  // rank asks for the nodes its edges name, in edge order, and the owners answer in that order.
  void child_values_spread(int t, std::vector<double>& values) {
    const Level& cur = levels_[t];
    const Level& nxt = levels_[t + 1];
    const std::vector<std::uint64_t>& first = first_[t + 1];
    const std::size_t edges = cur.edge_child.size();
    std::vector<std::uint32_t> from(edges);
    std::vector<ranks::Bytes> ask(R_);
    for (std::size_t e = 0; e < edges; ++e) {
      const int r = static_cast<int>(std::upper_bound(first.begin(), first.end(), cur.edge_child[e]) - first.begin()) - 1;
      from[e] = static_cast<std::uint32_t>(r);
      put(ask[r], static_cast<std::uint32_t>(cur.edge_child[e] - first[r]));
    }
    const std::vector<ranks::Bytes> asked = ranks::all_to_all(channel(), ask);
    std::vector<ranks::Bytes> answer(R_);
    for (int r = 0; r < R_; ++r)
      for (const unsigned char* p = asked[r].data(); p < asked[r].data() + asked[r].size();) {
        const auto local = take<std::uint32_t>(p);
        if (local >= nxt.n()) throw std::logic_error("bounds mode over ranks: a value asked of a node not held");
        put(answer[r], nxt.value[local]);
      }
    const std::vector<ranks::Bytes> answers = ranks::all_to_all(channel(), answer);
    std::vector<const unsigned char*> at(R_);
    for (int r = 0; r < R_; ++r) at[r] = answers[r].data();
    values.resize(edges);
    for (std::size_t e = 0; e < edges; ++e) values[e] = take<double>(at[from[e]]);
  }

  // A walk over the levels (the optimum's policy): items at level t's nodes by global index,
  // moved to the ranks that hold them; returns this rank's as (local index, payload), in the
  // order the ranks sent them.
  std::vector<std::pair<std::size_t, std::vector<int>>> route(int t, const std::vector<std::pair<std::uint64_t, std::vector<int>>>& items) {
    const std::vector<std::uint64_t>& first = first_[t];
    std::vector<ranks::Bytes> out(R_);
    for (const auto& [node, payload] : items) {
      const int r = static_cast<int>(std::upper_bound(first.begin(), first.end(), node) - first.begin()) - 1;
      put(out[r], static_cast<std::uint64_t>(node - first[r]));
      put(out[r], static_cast<std::uint32_t>(payload.size()));
      for (int v : payload) put(out[r], static_cast<std::int32_t>(v));
    }
    std::vector<std::pair<std::size_t, std::vector<int>>> mine;
    for (const ranks::Bytes& b : ranks::all_to_all(channel(), out))
      for (const unsigned char* p = b.data(); p < b.data() + b.size();) {
        const auto local = take<std::uint64_t>(p);
        std::vector<int> payload(take<std::uint32_t>(p));
        for (int& v : payload) v = take<std::int32_t>(p);
        mine.emplace_back(static_cast<std::size_t>(local), std::move(payload));
      }
    return mine;
  }
  bool spread() const { return spread_; }
  std::uint64_t first_node(int t) const { return first_[t][me_]; }

  // The number of distinct keys over all ranks (this rank's in `keys`, consumed): each key
  // counted by its owner.
  std::uint64_t distinct_over_ranks(std::vector<std::uint64_t>& keys) {
    if (spread_) {
      std::vector<ranks::Bytes> out(R_);
      for (std::uint64_t k : keys) put(out[owner_of(k)], k);
      std::vector<std::uint64_t>().swap(keys);
      for (const ranks::Bytes& b : ranks::all_to_all(channel(), out))
        for (const unsigned char* p = b.data(); p < b.data() + b.size();) keys.push_back(take<std::uint64_t>(p));
    }
    std::sort(keys.begin(), keys.end());
    const auto distinct = static_cast<std::uint64_t>(std::unique(keys.begin(), keys.end()) - keys.begin());
    std::vector<std::uint64_t>().swap(keys);
    return spread_ ? ranks::sum(channel(), distinct) : distinct;
  }

  [[noreturn]] void refuse(int step, double count, bool per_rank = false) const {
    std::ostringstream msg;
    msg << "backward induction at horizon " << o_.horizon << " holds " << count << " distinct beliefs at step " << step
        << (per_rank ? " on one MPI rank" : "") << ", over the limit of " << o_.max_beliefs << " ({" << o_.max_beliefs_name
        << "}" << (per_rank ? ", per rank" : "") << "); horizon " << step
        << " fits, or raise {" << o_.max_beliefs_name << "}";
    throw WorkRefused(msg.str());
  }

  const Model& m_;
  const BoundsOptions& o_;
  bool report_;
  int N_, S_, nA_, nO_, nAO_;
  int R_, me_;   // ranks, and this one
  bool spread_;  // the levels are spread over the ranks
  std::vector<std::vector<std::uint64_t>> first_;  // over ranks: [t][r] rank r's first node at level t, [t][R] the level's
  std::vector<std::uint64_t> exchanged_;           // over ranks: bytes sent per step, all ranks
  std::uint64_t unit_ = 0;                         // the node being made: its unit (BlockSums)
  std::vector<std::vector<std::vector<std::pair<int, double>>>> trans_;  // [a or 0][x]: (y, P(y | x, a))
  std::vector<double> emit_;
  std::vector<std::vector<std::pair<int, double>>> emit_nz_;
  std::vector<double> f_, acc_, u_;
  std::vector<char> mark_, acc_mark_;
  std::vector<int> touched_, acc_touched_;
  std::vector<Level> levels_;
  std::vector<double> per_action_, leaf_action_;  // per action: a node's sums; a leaf's sum_o G
  std::vector<double> node_sums_;                 // value_from_leaves' per-action sums (scratch)
  std::vector<int> last_choice_;                  // and the leaves' choices per (a, o)
  std::chrono::steady_clock::time_point start_ = std::chrono::steady_clock::now();
  LevelProjection steps_{1};
  double step_start_ = 0;
  std::vector<double> level_seconds_;  // each level's build time (a resumed run's projection)
};

// Two passes, rounding down and up, side by side on two threads (threads >= 2) or in turn: the
// first to fail stops the other, and its error is the one reported. Each pass runs under its
// own RoundingScope.
template <class LowerFn, class UpperFn>
void run_two_passes(int threads, LowerFn lower, UpperFn upper) {
  if (threads < 2) {
    {
      RoundingScope down(Dir::Down);
      lower(true);
    }
    RoundingScope up(Dir::Up);
    upper(true);
    return;
  }
  std::exception_ptr lower_error, upper_error;
  std::atomic<int> first_failure{0};  // 1: lower, 2: upper
  std::atomic<bool> cancelled{false};  // the first failure stops the other pass
  std::thread worker([&] {
    const MpfrThreadCaches caches;  // freed when the worker ends
    const CancelScope scope(cancelled);
    try {
      RoundingScope down(Dir::Down);
      lower(false);
    } catch (...) {
      lower_error = std::current_exception();
      int none = 0;
      first_failure.compare_exchange_strong(none, 1);
      cancelled = true;
    }
  });
  try {
    const CancelScope scope(cancelled);
    RoundingScope up(Dir::Up);
    upper(true);
  } catch (...) {
    upper_error = std::current_exception();
    int none = 0;
    first_failure.compare_exchange_strong(none, 2);
    cancelled = true;
  }
  worker.join();
  if (first_failure == 1) std::rethrow_exception(lower_error);
  if (first_failure == 2) std::rethrow_exception(upper_error);
}

// lower <= H <= upper (nats, from the two passes) into res, in bits when log2, each end
// rounded toward itself.
inline void entropy_enclosure(double lower, double upper, bool log2, BoundsResult& res) {
  double lo = std::max(lower, 0.0), hi = upper;
  const LogTable& table = log_table();
  {
    RoundingScope down(Dir::Down);
    if (log2) lo *= table.inv_ln2_lo;
  }
  {
    RoundingScope up(Dir::Up);
    if (log2) hi *= table.inv_ln2_hi;
  }
  res.lower = lo;
  res.upper = hi;
}

// The two passes' ends in order, as every run has them (an internal check: std::logic_error).
inline void check_passes_ordered(double lower, double upper) {
  if (!(lower <= upper)) throw std::logic_error("bounds mode: a lower pass above its upper pass");
}

// Runs a bounds computation. A resumed state is trusted once its checksum matches
// (level_file.hpp) and its arrays fit, but values changed behind a recomputed checksum (a
// crafted file) can still fail the run's own internal checks (std::logic_error), which no run
// from scratch does: such a failure is the checkpoint's, refused as a damaged checkpoint with
// its fix rather than reported as an internal error (found by fuzz_level).
template <class F>
auto resumable(const BoundsOptions& o, F&& run) {
  try {
    return run();
  } catch (const std::logic_error& e) {
    if (!o.checkpoint.enabled() || !o.checkpoint.resume) throw;
    throw InputError(o.checkpoint.file, "",
                     std::string("resumed into a state that fails the run's own checks (") + e.what() +
                         "): the checkpoint's values are not a run's",
                     "remove the checkpoint and start afresh without --resume");
  }
}

// A pass's bytes exchanged per step, added into the result's.
inline void add_exchanged(const std::vector<std::uint64_t>& pass, BoundsResult& res) {
  if (res.exchanged_per_step.size() < pass.size()) res.exchanged_per_step.resize(pass.size(), 0);
  for (std::size_t t = 0; t < pass.size(); ++t) res.exchanged_per_step[t] += pass[t];
}

// The common refusals of both uses.
inline void check_bounds_request(const Model& m, const BoundsOptions& o) {
  if (o.horizon < 0) throw InputError("", "{horizon}", "horizon must be >= 0");
  if (static_cast<long long>(m.n_states()) * static_cast<long long>(m.initial_support.size()) > 65535)
    throw WorkRefused("the belief pairs (s0, s) number over 65535; the bounds induction stores them as 16-bit indices");
  if (m.n_actions() > 255) throw WorkRefused("over 255 actions; the bounds induction stores choices in 8 bits");
}

}  // namespace apx::engine

// Certified bounds on H(S0 | Y_{0:T}) by two inductions in directed rounding (see bounds.hpp):
// for the best observation-based policy (min over actions) or for a given policy (expectation).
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
// No step needs an interval: one rounding mode per pass, set once per thread, and the logarithm
// is bounded by its own table-and-series code (MPFR only for the 256 table entries).
#include <mpfr.h>

#include <algorithm>
#include <atomic>
#include <cfenv>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <exception>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <thread>

#include "apx/bounds.hpp"
#include "apx/hash.hpp"
#include "apx/error.hpp"
#include "apx/numbers/directed.hpp"
#include "apx/projection.hpp"

namespace apx {

namespace {

// Directed rounding makes every addition's error one-sided, so a long sum drifts: terms go into an
// extended-precision block, and every 4096 nodes the block into the total.
struct BlockSums {
  std::vector<long double> block, total;
  std::uint64_t nodes = 0;
  void resize(std::size_t n) {
    block.assign(n, 0.0L);
    total = block;
  }
  std::size_t size() const { return block.size(); }
  void add(std::size_t i, double v) { block[i] += static_cast<long double>(v); }
  void end_node() {
    if (++nodes % 4096 == 0) flush();
  }
  void flush() {
    for (std::size_t i = 0; i < block.size(); ++i) {
      total[i] += block[i];
      block[i] = 0;
    }
  }
  std::vector<double> sums() {  // each rounded with the FPU's direction
    flush();
    return std::vector<double>(total.begin(), total.end());
  }
};

template <Dir D>
class BoundPass {
 public:
  struct Result {
    double value = 0;            // W_0(F_root), nats
    std::vector<double> score;   // gradient: A_{q,a} = sum_y P(y) h(y) N_{q,a}(y), nats, [q * |A| + a]
    std::vector<double> residual;  // posterior: sum_{y_{0:t}} R_k(P(., y_{0:t})), [t * |S0| + k]
    std::vector<std::uint64_t> nodes_per_step;
    std::uint64_t leaves = 0;
    Policy policy;
    std::vector<char> reachable;
    std::vector<std::pair<std::vector<int>, int>> table_rows;  // walk: (history, action)
  };

  // policy == nullptr: the optimum (min over actions); else that policy's H.
  BoundPass(const Model& m, const Policy* policy, const BoundsOptions& o, bool report, bool extract)
      : m_(m), policy_(policy), o_(o), report_(report), extract_(extract && !policy), N_(m.n_states()),
        S_(static_cast<int>(m.initial_support.size())), nA_(m.n_actions()), nO_(m.n_obs()), nAO_(nA_ * nO_) {
    if (policy_) pi_ = policy_probability_bounds(*policy_, D == Dir::Down ? -1 : D == Dir::Up ? 1 : 0);
    grad_ = policy_ && o.gradient;
    post_ = policy_ && o.posterior;
    mass_ = grad_ || post_;
    if (post_) resid_.resize(static_cast<std::size_t>(o.horizon + 1) * S_);
    count_last_ = !policy_ && report_ && o.horizon > 0;
    walk_ = !policy_ && report_ && !extract_ && o.extract_policy;
    if (grad_) {
      score_.resize(static_cast<std::size_t>(policy_->n_memory()) * nA_);
      cacc_.assign(score_.size(), 0.0);
      cmark_.assign(score_.size(), 0);
    }
    trans_.resize(N_);
    emit_.assign(static_cast<std::size_t>(N_) * nAO_, 0.0);
    emit_nz_.resize(N_);
    for (int x = 0; x < N_; ++x) {
      for (int y = 0; y < N_; ++y)
        if (m.transition[x][y] != 0) trans_[x].emplace_back(y, round_rational(m.transition[x][y], D));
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
  }

  Result run() {
    const int T = o_.horizon;
    Result res;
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
    res.nodes_per_step.push_back(1);
    root.count = 1;
    root.q.assign(1, 0);
    root.mass.assign(1, 1.0);
    root.cstart.assign(2, 0);
    if (T == 0) {
      for (std::size_t i = 0; i < root.idx.size(); ++i) touch(root.idx[i], root.val[i]);
      int choice = 0;
      res.value = leaf(0, &choice);
      if (post_) add_residual(0, 1.0, 0);
      clear_f();
      res.residual = resid_.sums();
      res.leaves = 1;
      if (grad_)
        for (int a = 0; a < nA_; ++a) score_.add(a, pi_[a] * leaf_action_[a]);
      res.score = score_.sums();
      if (extract_) {
        res.policy = empty_policy(m_, 0);
        res.policy.param = Parameterization::Probabilities;
        res.policy.file = "(optimal policy)";
        res.policy.values.assign(1, std::vector<Rational>(nA_, Rational(0)));
        res.policy.values[0][choice] = 1;
        res.reachable.assign(1, 1);
      }
      if (walk_) res.table_rows = {{{}, choice}};
      return res;
    }
    // levels 1 .. T-1; the nodes of level T-1 get their values from their leaves (evaluated on the
    // fly, not merged) as they are made, and their vectors are kept only to extract the policy
    if (post_) node_residual(root, 0, 0, 1.0, 0);
    if (T == 1) {
      root.value.assign(1, 0.0);
      root.choice.assign(1, 0);
      root.value[0] = value_from_leaves(root, 0, 0, &root.choice[0], res.leaves, 1.0, nullptr, nullptr);
    }
    for (int t = 0; t + 1 < T; ++t) {
      build_next(t, t + 2 == T, res.leaves);
      res.nodes_per_step.push_back(levels_[t + 1].n());
    }
    if (count_last_) {  // the last step's distinct beliefs, by their merge keys' hashes (a count only)
      std::sort(last_keys_.begin(), last_keys_.end());
      res.nodes_per_step.push_back(static_cast<std::uint64_t>(std::unique(last_keys_.begin(), last_keys_.end()) - last_keys_.begin()));
      std::vector<std::uint64_t>().swap(last_keys_);
    }
    // backward: W_t = min_a sum_o c W_{t+1}(child)
    for (int t = T - 2; t >= 0; --t) {
      Level& cur = levels_[t];
      const Level& nxt = levels_[t + 1];
      cur.value.assign(cur.n(), 0.0);
      cur.choice.assign(cur.n(), 0);
      for (std::size_t n = 0; n < cur.n(); ++n) {
        std::fill(per_action_.begin(), per_action_.end(), 0.0);
        for (std::size_t e = cur.edge_start[n]; e < cur.edge_start[n + 1]; ++e)
          per_action_[cur.edge_ao[e] / nO_] += cur.edge_scale[e] * nxt.value[cur.edge_child[e]];
        int choice = 0;
        cur.value[n] = combine(cur.q[n], &choice);
        cur.choice[n] = static_cast<std::uint8_t>(choice);
      }
      if (!extract_ && !walk_) levels_[t + 1] = Level();  // release as we go
    }
    res.value = levels_[0].value[0];
    res.score = score_.sums();
    res.residual = resid_.sums();
    if (extract_) extract_policy(res);
    if (walk_) walk_table(res);
    return res;
  }

 private:
  struct Level {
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
    // gradient: K = sum over the node's histories h of kappa_h (F_h ~ kappa_h g), and the count
    // masses C_{q,a} = sum_h kappa_h N_{q,a}(h) as sparse [cstart[n], cstart[n + 1]) entries
    std::vector<double> mass;
    std::vector<std::uint64_t> cstart;
    std::vector<std::uint32_t> ckey;  // q * |A| + a
    std::vector<double> cval;
    std::size_t count = 0;
    std::size_t n() const { return count; }
  };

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
    if (o_.max_seconds > 0 && seconds() >= 1) {
      const double projected = steps_.total(within, in_step) * (o_.threads >= 2 ? 1 : 2);  // one pass, or both in turn
      if (projected > o_.max_seconds) {
        std::ostringstream msg;
        msg << "bounds mode at horizon " << o_.horizon << " is projected to take " << seconds_text(projected) << " ("
            << static_cast<long long>(seconds()) << " s so far), over --max-seconds " << o_.max_seconds
            << "; a smaller --merge-bits is faster with wider enclosures, or lower the horizon, or raise --max-seconds";
        throw WorkRefused(msg.str());
      }
    }
  }
  double seconds() const { return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count(); }
  std::chrono::steady_clock::time_point start_ = std::chrono::steady_clock::now();
  LevelProjection steps_{1};
  double step_start_ = 0;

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
    for (std::uint64_t k = L.start[n]; k < L.start[n + 1]; ++k) {
      const int i = L.idx[k];
      const int j = i / N_, x = i % N_;
      const double ex = emit_[x * nAO_ + ao];
      if (ex == 0) continue;
      const double v = L.val[k] * ex;
      for (const auto& [y, p] : trans_[x]) touch(j * N_ + y, v * p);
    }
    std::sort(touched_.begin(), touched_.end());
    double c = 0;
    for (int i : touched_) c += f_[i];
    return c;
  }

  // The node's value from per_action_[a] = sum_o c W(child): the minimum (its argmin in
  // *choice) or the policy's expectation at memory q.
  double combine(std::uint32_t q, int* choice) const {
    if (policy_) {
      double sum = 0;
      for (int a = 0; a < nA_; ++a) sum += pi_[static_cast<std::size_t>(q) * nA_ + a] * per_action_[a];
      return sum;
    }
    double best = per_action_[0];
    int best_a = 0;
    for (int a = 1; a < nA_; ++a)
      if (per_action_[a] < best) {
        best = per_action_[a];
        best_a = a;
      }
    if (choice) *choice = best_a;
    return best;
  }
  bool acts(std::uint32_t q, int a) const { return !policy_ || pi_[static_cast<std::size_t>(q) * nA_ + a] > 0; }

  // W_T at f (touched_), memory q: sum_o G(u_{a,o}) per last action, combined.
  double leaf(std::uint32_t q, int* choice) {
    const LogTable& t = table();
    fill_u();
    for (int a = 0; a < nA_; ++a) {
      double sum = 0;
      for (int ob = 0; ob < nO_ && acts(q, a); ++ob) {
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
    per_action_.swap(leaf_action_);
    const double v = combine(q, choice);
    per_action_.swap(leaf_action_);
    return v;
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

  // Posterior: the expected posterior of the true type k at step t is
  //   E[P(S0 = k | Y_{0:t}) | S0 = k] = 1 - sum_{y_{0:t}} R_k(u_y) / P(S0 = k),
  //   R_k(u) = u_k v / (u_k + v),  v = sum_{j != k} u_j,
  // since u_k^2 / |u| = u_k - R_k(u). R_k is concave, homogeneous and nondecreasing, so the two
  // passes bound its sum like H. Adds weight * sum_a pi(a|q) sum_o R_k(u_{a,o}) for u_ as filled.
  void add_residual(int t, double weight, std::uint32_t q) {
    for (int a = 0; a < nA_; ++a) {
      if (!acts(q, a)) continue;
      const double w = weight * pi_[static_cast<std::size_t>(q) * nA_ + a];
      for (int ob = 0; ob < nO_; ++ob) {
        const double* u = &u_[(a * nO_ + ob) * S_];
        for (int k = 0; k < S_; ++k) {
          if (u[k] <= 0) continue;
          double v = 0;
          for (int j = 0; j < S_; ++j)
            if (j != k) v += u[j];
          if (v <= 0) continue;
          const double den = -(-u[k] - v);  // rounded against D
          resid_.add(static_cast<std::size_t>(t) * S_ + k, w * (u[k] * v / den));
        }
      }
    }
    resid_.end_node();
  }
  // The same for a stored or streamed node's own vector (step t, before its emission).
  void node_residual(const Level& L, std::size_t n, int t, double mass, std::uint32_t q) {
    for (std::uint64_t k = L.start[n]; k < L.start[n + 1]; ++k) touch(L.idx[k], L.val[k]);
    fill_u();
    add_residual(t, mass, q);
    clear_f();
  }

  // A node of step T-1: its children are the leaves, W_T(child) evaluated as they arise. With the
  // gradient, the node (mass K, count masses C over [ckey, cval)) adds to A_{q,a} what its
  // histories' completions contribute: C V plus K times the counts of the last two steps,
  //   A_{q_n, a}  += K pi(a | q_n) sum_o W_T(f_{a,o}),
  //   A_{q', a''} += K pi(a | q_n) pi(a'' | q') S_{a''}(f_{a,o}),  q' = next(q_n, o),
  // with S_{a''} the leaf's sum over its last observation under action a''.
  double value_from_leaves(const Level& L, std::size_t n, std::uint32_t q, std::uint8_t* choice, std::uint64_t& leaves,
                           double mass, const std::uint32_t* ckey, const double* cval, std::size_t ccount = 0) {
    std::vector<double>& sums = node_sums_;
    std::vector<int>& last_choice = last_choice_;  // the leaf's best action per (a, o)
    sums.assign(nA_, 0.0);
    last_choice.assign(nAO_, -1);
    for (int a = 0; a < nA_; ++a)
      for (int ob = 0; ob < nO_ && acts(q, a); ++ob) {
        const double c = child(L, n, a * nO_ + ob);
        if (c > 0) {
          const std::uint32_t q2 = policy_ ? static_cast<std::uint32_t>(policy_->next[q][ob]) : 0;
          const double w = leaf(q2, &last_choice[a * nO_ + ob]);
          sums[a] += w;
          ++leaves;
          if (count_last_) last_keys_.push_back(key_hash(c, q2));
          if (post_) add_residual(o_.horizon, mass * pi_[static_cast<std::size_t>(q) * nA_ + a], q2);  // u_ as the leaf filled it
          if (grad_) {
            const double k = mass * pi_[static_cast<std::size_t>(q) * nA_ + a];
            score_.add(static_cast<std::size_t>(q) * nA_ + a, k * w);
            for (int a2 = 0; a2 < nA_; ++a2)
              score_.add(static_cast<std::size_t>(q2) * nA_ + a2, k * pi_[static_cast<std::size_t>(q2) * nA_ + a2] * leaf_action_[a2]);
          }
        }
        clear_f();
      }
    per_action_ = sums;
    int ch = 0;
    const double v = combine(q, &ch);
    *choice = static_cast<std::uint8_t>(ch);
    if (walk_)
      for (int ob = 0; ob < nO_; ++ob) leaf_choices_.push_back(static_cast<std::uint8_t>(last_choice[ch * nO_ + ob] < 0 ? 255 : last_choice[ch * nO_ + ob]));
    if (grad_) {
      for (std::size_t e = 0; e < ccount; ++e) score_.add(ckey[e], cval[e] * v);
      score_.end_node();
    }
    return v;
  }


  void count_add(std::uint32_t key, double v) {
    if (!cmark_[key]) {
      cmark_[key] = 1;
      ctouched_.push_back(key);
    }
    cacc_[key] += v;
  }

  // The merge key of g = f / c: its entries on a 2^-merge_bits grid.
  std::uint64_t key_hash(double c, std::uint32_t q) {
    std::uint64_t h = hash::combine(0x12345678, q);
    for (int i : touched_) {
      const long long q = std::llround(std::ldexp(f_[i] / c, o_.merge_bits));
      if (q != 0) h = hash::combine(hash::combine(h, static_cast<std::uint64_t>(i)), static_cast<std::uint64_t>(q));
    }
    return h;
  }

  // Level t + 1 from level t: every child, keyed; members of a key merged into one node. With
  // `last`, each new node's value is computed from its leaves at once.
  void build_next(int t, bool last, std::uint64_t& leaves) {
    Level& cur = levels_[t];
    Level& nxt = levels_[t + 1];
    struct Tuple {
      std::uint64_t hash;
      std::uint32_t pos;  // edge position, parent-major in (a, o) order
      std::uint32_t parent;
      std::uint32_t q;    // the child's memory state
    };
    std::vector<Tuple> tuples;
    // the share of the step's time spent making children (the last step's merging also
    // evaluates every leaf), for the progress fraction
    const double children_share = last ? 0.05 : 0.25;
    cur.edge_start.assign(1, 0);
    for (std::size_t n = 0; n < cur.n(); ++n) {
      if ((n & 1023) == 0) {
        throw_if_interrupted();
        progress(t, children_share * n / cur.n(), "step " + std::to_string(t + 1) + ": children");
      }
      for (int ao = 0; ao < nAO_; ++ao) {
        if (!acts(cur.q[n], ao / nO_)) continue;
        const double c = child(cur, n, ao);
        if (c > 0) {
          if (tuples.size() >= std::numeric_limits<std::uint32_t>::max()) refuse(t + 1, static_cast<double>(tuples.size()));
          const std::uint32_t q = policy_ ? static_cast<std::uint32_t>(policy_->next[cur.q[n]][ao % nO_]) : 0;
          tuples.push_back({key_hash(c, q), static_cast<std::uint32_t>(tuples.size()), static_cast<std::uint32_t>(n), q});
          cur.edge_ao.push_back(static_cast<std::uint16_t>(ao));
        }
        clear_f();
      }
      cur.edge_start.push_back(tuples.size());
    }
    // one node per (hash, memory state): a hash collision only merges more (still sound), but
    // distinct memory states must never share a node
    std::sort(tuples.begin(), tuples.end(), [](const Tuple& a, const Tuple& b) {
      return a.hash != b.hash ? a.hash < b.hash : a.q != b.q ? a.q < b.q : a.pos < b.pos;
    });
    auto same = [&](std::size_t i, std::size_t k) { return tuples[i].hash == tuples[k].hash && tuples[i].q == tuples[k].q; };
    std::size_t distinct = 0;
    for (std::size_t i = 0; i < tuples.size(); ++i) distinct += i == 0 || !same(i, i - 1);
    if (static_cast<double>(distinct) > o_.max_beliefs) refuse(t + 1, static_cast<double>(distinct));
    cur.edge_child.assign(tuples.size(), 0);
    cur.edge_scale.assign(tuples.size(), 0.0);
    nxt.start.assign(1, 0);
    const bool keep = !last || extract_;
    if (last) {
      nxt.value.reserve(distinct);
      nxt.choice.reserve(distinct);
    }
    Level one;  // a streamed node
    std::vector<int> acc_touched;
    if (grad_) nxt.cstart.assign(1, 0);
    std::vector<std::uint32_t> ckeys;
    std::vector<double> cvals;
    for (std::size_t i = 0, g = 0; i < tuples.size(); ++g) {
      if ((g & 1023) == 0) {
        throw_if_interrupted();
        progress(t, children_share + (1 - children_share) * i / tuples.size(), "step " + std::to_string(t + 1) + ": merging");
      }
      std::size_t end = i;
      while (end < tuples.size() && same(end, i)) ++end;
      nxt.q.push_back(tuples[i].q);
      // merge the members: componentwise minimum (Down), maximum (Up), the first (Nearest)
      double mass = 0;
      for (std::size_t k = i; k < end; ++k) {
        const Tuple& tu = tuples[k];
        const double c = child(cur, tu.parent, cur.edge_ao[tu.pos]);
        cur.edge_child[tu.pos] = static_cast<std::uint32_t>(g);
        cur.edge_scale[tu.pos] = c;
        if (mass_) {  // the child's histories: the parent's, times pi(a | q_parent) c, one more visit of (q_parent, a)
          const std::uint32_t key = cur.q[tu.parent] * static_cast<std::uint32_t>(nA_) + cur.edge_ao[tu.pos] / nO_;
          const double step = pi_[key] * c;
          const double kp = cur.mass[tu.parent] * step;
          mass += kp;
          if (grad_)
            for (std::uint64_t e = cur.cstart[tu.parent]; e < cur.cstart[tu.parent + 1]; ++e)
            count_add(cur.ckey[e], cur.cval[e] * step);
          if (grad_) count_add(key, kp);
        }
        if (k == i) {
          for (int x : touched_) {
            acc_[x] = f_[x] / c;
            acc_mark_[x] = 1;
            acc_touched.push_back(x);
          }
        } else if (D == Dir::Down) {
          for (int x : acc_touched) acc_[x] = mark_[x] ? std::min(acc_[x], f_[x] / c) : 0.0;
        } else if (D == Dir::Up) {
          for (int x : touched_) {
            const double v = f_[x] / c;
            if (!acc_mark_[x]) {
              acc_mark_[x] = 1;
              acc_touched.push_back(x);
              acc_[x] = v;
            } else {
              acc_[x] = std::max(acc_[x], v);
            }
          }
        }
        clear_f();
      }
      std::sort(acc_touched.begin(), acc_touched.end());
      Level& into = keep ? nxt : one;
      if (!keep) {
        one.idx.clear();
        one.val.clear();
        one.start.assign(1, 0);
      }
      const std::size_t first = into.start.size() - 1;
      for (int x : acc_touched) {
        if (acc_[x] != 0) {
          into.idx.push_back(static_cast<std::uint16_t>(x));
          into.val.push_back(acc_[x]);
        }
        acc_[x] = 0;
        acc_mark_[x] = 0;
      }
      acc_touched.clear();
      into.start.push_back(into.idx.size());
      ++nxt.count;
      if (grad_) {
        std::sort(ctouched_.begin(), ctouched_.end());
        ckeys.clear();
        cvals.clear();
        for (std::uint32_t key : ctouched_) {
          ckeys.push_back(key);
          cvals.push_back(cacc_[key]);
          cacc_[key] = 0;
          cmark_[key] = 0;
        }
        ctouched_.clear();
        if (!last) {
          nxt.ckey.insert(nxt.ckey.end(), ckeys.begin(), ckeys.end());
          nxt.cval.insert(nxt.cval.end(), cvals.begin(), cvals.end());
          nxt.cstart.push_back(nxt.ckey.size());
        }
      }
      if (mass_ && !last) nxt.mass.push_back(mass);
      if (post_) node_residual(into, first, t + 1, mass, tuples[i].q);
      if (last) {
        std::uint8_t choice = 0;
        nxt.value.push_back(value_from_leaves(into, first, tuples[i].q, &choice, leaves, mass, ckeys.data(), cvals.data(), ckeys.size()));
        nxt.choice.push_back(choice);
      }
      i = end;
    }
    // the parent level's vectors are no longer needed unless the policy is extracted
    if (!extract_) {
      std::vector<std::uint16_t>().swap(cur.idx);
      std::vector<double>().swap(cur.val);
    }
    std::vector<double>().swap(cur.mass);
    std::vector<std::uint64_t>().swap(cur.cstart);
    std::vector<std::uint32_t>().swap(cur.ckey);
    std::vector<double>().swap(cur.cval);
  }

  [[noreturn]] void refuse(int step, double count) const {
    std::ostringstream msg;
    msg << "backward induction at horizon " << o_.horizon << " holds " << count << " distinct beliefs at step " << step
        << ", over the limit of " << o_.max_beliefs << " (--max-beliefs); horizon " << step << " fits, or raise --max-beliefs";
    throw WorkRefused(msg.str());
  }

  // The optimal policy's rows, history -> action, for the histories that occur under it: the walk
  // follows the chosen action's edges, and the last step's choices were kept per (node, o).
  void walk_table(Result& res) {
    const int T = o_.horizon;
    constexpr std::size_t kMaxRows = 1000000;
    std::vector<std::pair<std::vector<int>, int>> rows;
    std::vector<std::tuple<int, std::size_t, std::vector<int>>> stack{{0, 0, {}}};
    while (!stack.empty()) {
      auto [t, n, h] = stack.back();
      stack.pop_back();
      if (rows.size() > kMaxRows) return;  // too many to write
      const Level& L = levels_[t];
      const int a = L.choice[n];
      rows.emplace_back(h, a);
      if (t == T - 1) {
        for (int ob = 0; ob < nO_; ++ob) {
          const std::uint8_t last = leaf_choices_[n * static_cast<std::size_t>(nO_) + ob];
          if (last == 255) continue;
          auto h2 = h;
          h2.push_back(ob);
          rows.emplace_back(std::move(h2), last);
        }
        continue;
      }
      for (std::uint64_t e = L.edge_start[n]; e < L.edge_start[n + 1]; ++e)
        if (L.edge_ao[e] / nO_ == a) {
          auto h2 = h;
          h2.push_back(L.edge_ao[e] % nO_);
          stack.emplace_back(t + 1, L.edge_child[e], std::move(h2));
        }
    }
    std::sort(rows.begin(), rows.end());
    res.table_rows = std::move(rows);
  }

  // The upper pass's choices as a K = T policy (each merged node's choice serves all its
  // histories, and by monotonicity its value stays below the node's upper bound).
  void extract_policy(Result& res) {
    const int T = o_.horizon;
    Policy p;
    try {
      p = empty_policy(m_, T);
    } catch (const WorkRefused&) {
      return;
    }
    p.param = Parameterization::Probabilities;
    p.file = "(optimal policy)";
    p.values.assign(p.n_memory(), std::vector<Rational>(nA_, Rational(0)));
    std::vector<char> set(p.n_memory(), 0);
    std::vector<std::tuple<int, std::size_t, int>> stack{{0, 0, 0}};
    while (!stack.empty()) {
      auto [t, n, q] = stack.back();
      stack.pop_back();
      const Level& L = levels_[t];
      const int a = L.choice[n];
      p.values[q][a] = 1;
      set[q] = 1;
      if (t == T - 1) {
        for (int ob = 0; ob < nO_; ++ob) {
          if (child(L, n, a * nO_ + ob) > 0) {
            int a_last = 0;
            leaf(0, &a_last);
            const int q2 = p.next[q][ob];
            p.values[q2][a_last] = 1;
            set[q2] = 1;
          }
          clear_f();
        }
        continue;
      }
      for (std::uint64_t e = L.edge_start[n]; e < L.edge_start[n + 1]; ++e)
        if (L.edge_ao[e] / nO_ == a) stack.emplace_back(t + 1, L.edge_child[e], p.next[q][L.edge_ao[e] % nO_]);
    }
    for (int q = 0; q < p.n_memory(); ++q)
      if (!set[q]) p.values[q][0] = 1;
    res.reachable = std::move(set);
    res.policy = std::move(p);
  }

  static const LogTable& table() { return log_table(); }

  const Model& m_;
  const Policy* policy_;
  const BoundsOptions& o_;
  std::vector<double> pi_;  // [q * nA + a]: pi(a | q) rounded with D
  bool grad_ = false, post_ = false, mass_ = false;
  BlockSums resid_;  // posterior: R sums per (step, type)
  bool count_last_ = false;                 // optimum: count the last step's distinct beliefs
  bool walk_ = false;                       // optimum, policy too large to extract: walk the table of its rows
  std::vector<std::uint8_t> leaf_choices_;  // walk: per node of step T-1 (in order) and o, the last action (255: none)
  std::vector<std::uint64_t> last_keys_;
  BlockSums score_;  // gradient: A_{q,a}
  std::vector<double> node_sums_;  // value_from_leaves' per-action sums and leaf choices (scratch)
  std::vector<int> last_choice_;
  std::vector<double> cacc_;  // a node's count masses being merged
  std::vector<char> cmark_;
  std::vector<std::uint32_t> ctouched_;
  std::vector<double> per_action_ = std::vector<double>(static_cast<std::size_t>(m_.n_actions()), 0.0), leaf_action_ = per_action_;
  bool report_, extract_;
  int N_, S_, nA_, nO_, nAO_;
  std::vector<std::vector<std::pair<int, double>>> trans_;
  std::vector<double> emit_;
  std::vector<std::vector<std::pair<int, double>>> emit_nz_;
  std::vector<double> f_, acc_, u_;
  std::vector<char> mark_, acc_mark_;
  std::vector<int> touched_;
  std::vector<Level> levels_;
};

// Run one pass with the FPU rounding in its direction (the mode is per thread).
template <Dir D>
typename BoundPass<D>::Result run_pass(const Model& m, const Policy* p, const BoundsOptions& o, bool report, bool extract) {
  RoundingScope rounding(D);
  return BoundPass<D>(m, p, o, report, extract).run();
}

// dH/dtheta_{q,a} = A_{q,a} - pi(a|q) sum_b A_{q,b}: lower from (A_lo, pi_hi, sum A_hi), upper from
// (A_hi, pi_lo, sum A_lo), each end rounded toward itself; then to bits.
void gradient_enclosure(const Policy& p, const std::vector<double>& a_lo, const std::vector<double>& a_hi, bool log2,
                        const LogTable& t, BoundsResult& res) {
  const std::vector<double> pi_lo = policy_probability_bounds(p, -1), pi_hi = policy_probability_bounds(p, 1);
  const std::size_t nA = static_cast<std::size_t>(p.n_actions);
  const int saved = std::fegetround();
  res.gradient_lower.assign(a_lo.size(), 0.0);
  res.gradient_upper.assign(a_lo.size(), 0.0);
  for (std::size_t i = 0; i < a_lo.size(); ++i) {
    const std::size_t row = i / nA * nA;
    std::fesetround(FE_UPWARD);
    double sum_hi = 0;
    for (std::size_t b = 0; b < nA; ++b) sum_hi += a_hi[row + b];
    const double sub_hi = pi_hi[i] * sum_hi;
    std::fesetround(FE_DOWNWARD);
    double sum_lo = 0;
    for (std::size_t b = 0; b < nA; ++b) sum_lo += a_lo[row + b];
    const double sub_lo = pi_lo[i] * sum_lo;
    double lo = a_lo[i] - sub_hi;
    if (log2) lo *= lo >= 0 ? t.inv_ln2_lo : t.inv_ln2_hi;
    std::fesetround(FE_UPWARD);
    double hi = a_hi[i] - sub_lo;
    if (log2) hi *= hi >= 0 ? t.inv_ln2_hi : t.inv_ln2_lo;
    res.gradient_lower[i] = lo;
    res.gradient_upper[i] = hi;
  }
  std::fesetround(saved);
}

BoundsResult run_bounds(const Model& m, const Policy* p, const BoundsOptions& o) {
  if (o.horizon < 0) throw InputError("", "--horizon", "horizon must be >= 0");
  if (static_cast<long long>(m.n_states()) * static_cast<long long>(m.initial_support.size()) > 65535)
    throw WorkRefused("the belief pairs (s0, s) number over 65535; the bounds induction stores them as 16-bit indices");
  if (m.n_actions() > 255) throw WorkRefused("over 255 actions; the bounds induction stores choices in 8 bits");
  if (p && (p->n_obs != m.n_obs() || p->n_actions != m.n_actions())) throw InputError("", "", "policy was read for a different model");
  const auto t0 = std::chrono::steady_clock::now();
  clear_interrupt();
  BoundsResult res;
  const LogTable& table = log_table();
  // keep every level for the policy table only when the table fits (memory K = T)
  double histories = 0, power = 1;
  for (int t = 0; t <= o.horizon && histories <= o.max_policy_histories; ++t, power *= m.n_obs()) histories += power;
  const bool extract = !p && o.extract_policy && histories <= o.max_policy_histories;
  auto finish = [&](auto& r) {
    res.table_rows = std::move(r.table_rows);
    res.nodes_per_step = r.nodes_per_step;
    res.leaves = r.leaves;
    res.policy = std::move(r.policy);
    res.reachable = std::move(r.reachable);
  };
  if (!o.certified) {
    auto r = run_pass<Dir::Nearest>(m, p, o, true, extract);
    res.lower = res.upper = o.log2 ? r.value / std::log(2.0) : r.value;
    if (p && o.posterior) {
      const std::size_t S = m.initial_support.size();
      for (std::size_t i = 0; i < r.residual.size(); ++i) {
        const double e = 1.0 - r.residual[i] / m.initial[m.initial_support[i % S]].convert_to<double>();
        res.posterior_lower.push_back(e);
        res.posterior_upper.push_back(e);
      }
    }
    if (p && o.gradient) {
      const std::vector<double> pi = policy_probability_bounds(*p, 0);
      const std::size_t nA = static_cast<std::size_t>(p->n_actions);
      for (std::size_t i = 0; i < r.score.size(); ++i) {
        double total = 0;
        for (std::size_t b = 0; b < nA; ++b) total += r.score[i / nA * nA + b];
        const double g = (r.score[i] - pi[i] * total) / (o.log2 ? std::log(2.0) : 1.0);
        res.gradient_lower.push_back(g);
        res.gradient_upper.push_back(g);
      }
    }
    finish(r);
  } else {
    typename BoundPass<Dir::Down>::Result lower;
    typename BoundPass<Dir::Up>::Result upper;
    if (o.threads >= 2) {
      // the first pass to fail stops the other, and its error is the one reported
      std::exception_ptr lower_error, upper_error;
      std::atomic<int> first_failure{0};  // 1: lower, 2: upper
      std::thread worker([&] {
        try {
          lower = run_pass<Dir::Down>(m, p, o, false, false);
        } catch (...) {
          lower_error = std::current_exception();
          int none = 0;
          first_failure.compare_exchange_strong(none, 1);
          request_interrupt();
        }
      });
      try {
        upper = run_pass<Dir::Up>(m, p, o, true, extract);
      } catch (...) {
        upper_error = std::current_exception();
        int none = 0;
        first_failure.compare_exchange_strong(none, 2);
        request_interrupt();
      }
      worker.join();
      if (first_failure == 1) std::rethrow_exception(lower_error);
      if (first_failure == 2) std::rethrow_exception(upper_error);
    } else {
      lower = run_pass<Dir::Down>(m, p, o, true, false);
      upper = run_pass<Dir::Up>(m, p, o, true, extract);
    }
    double lo = std::max(lower.value, 0.0), hi = upper.value;
    const int saved = std::fegetround();
    std::fesetround(FE_DOWNWARD);
    if (o.log2) lo *= table.inv_ln2_lo;
    std::fesetround(FE_UPWARD);
    if (o.log2) hi *= table.inv_ln2_hi;
    std::fesetround(saved);
    res.lower = lo;
    res.upper = hi;
    if (p && o.gradient) gradient_enclosure(*p, lower.score, upper.score, o.log2, table, res);
    if (p && o.posterior) {
      // lower end from the largest residual and the smallest prior, and back
      const std::size_t S = m.initial_support.size();
      const int saved = std::fegetround();
      for (std::size_t i = 0; i < lower.residual.size(); ++i) {
        const Rational& prior = m.initial[m.initial_support[i % S]];
        std::fesetround(FE_UPWARD);
        const double worst = upper.residual[i] / round_rational(prior, Dir::Down);
        std::fesetround(FE_DOWNWARD);
        const double best = lower.residual[i] / round_rational(prior, Dir::Up);
        const double lo = 1.0 - worst;
        std::fesetround(FE_UPWARD);
        const double hi = 1.0 - best;
        res.posterior_lower.push_back(std::max(lo, 0.0));
        res.posterior_upper.push_back(std::min(hi, 1.0));
      }
      std::fesetround(saved);
    }
    finish(upper);
  }
  res.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return res;
}

}  // namespace

std::vector<double> policy_probability_bounds(const Policy& p, int direction) {
  const Dir d = direction < 0 ? Dir::Down : direction > 0 ? Dir::Up : Dir::Nearest;
  const int nQ = p.n_memory(), nA = p.n_actions;
  std::vector<double> out(static_cast<std::size_t>(nQ) * nA, 0.0);
  if (p.param == Parameterization::Probabilities) {
    for (int q = 0; q < nQ; ++q)
      for (int a = 0; a < nA; ++a) out[static_cast<std::size_t>(q) * nA + a] = round_rational(p.values[q][a], d);
    return out;
  }
  // logits: pi(a | q) = 1 / sum_b exp(theta_b - theta_a); for a bound in direction d the sum is
  // bounded in the other direction, each difference exact as a rational
  const mpfr_rnd_t toward = mpfr_rounding(d);
  const mpfr_rnd_t against = d == Dir::Down ? MPFR_RNDU : d == Dir::Up ? MPFR_RNDD : MPFR_RNDN;
  mpfr_t term, sum;
  mpfr_init2(term, 64);
  mpfr_init2(sum, 64);
  for (int q = 0; q < nQ; ++q)
    for (int a = 0; a < nA; ++a) {
      mpfr_set_ui(sum, 0, MPFR_RNDN);
      for (int b = 0; b < nA; ++b) {
        const Rational diff = p.values[q][b] - p.values[q][a];
        mpfr_set_q(term, diff.backend().data(), against);
        mpfr_exp(term, term, against);
        mpfr_add(sum, sum, term, against);
      }
      mpfr_ui_div(term, 1, sum, toward);
      out[static_cast<std::size_t>(q) * nA + a] = mpfr_get_d(term, toward);
    }
  mpfr_clear(term);
  mpfr_clear(sum);
  return out;
}

BoundsResult bounds_optimum(const Model& m, const BoundsOptions& o) { return run_bounds(m, nullptr, o); }
BoundsResult bounds_policy_entropy(const Model& m, const Policy& p, const BoundsOptions& o) { return run_bounds(m, &p, o); }

}  // namespace apx

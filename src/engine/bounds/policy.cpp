// bounds_policy_entropy: H(S0 | Y_{0:T}) under a policy, by the belief induction
// (induction.hpp) with the expectation under pi(a | q) (rounded with the pass), the node keyed
// by (memory state, belief); with the gradient (score identity) and the expected posteriors
// bounded by the same two passes.
#include <mpfr.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <utility>

#include "apx/engine/bounds.hpp"
#include "apx/numbers/interval.hpp"
#include "../score_identity.hpp"
#include "passes.hpp"

namespace apx {

namespace {
using engine::BeliefInduction;
using engine::BeliefLevel;
using engine::BlockSums;
using engine::PassDir;

// One node's sums over sparse keys: dense storage, the touched keys listed.
struct SparseSums {
  std::vector<double> acc;
  std::vector<char> mark;
  std::vector<std::uint32_t> touched;
  void resize(std::size_t n) {
    acc.assign(n, 0.0);
    mark.assign(n, 0);
  }
  void add(std::uint32_t key, double v) {
    if (!mark[key]) {
      mark[key] = 1;
      touched.push_back(key);
    }
    acc[key] += v;
  }
  // The sums in key order into (keys, vals); then empty.
  void take_sorted(std::vector<std::uint32_t>& keys, std::vector<double>& vals) {
    std::sort(touched.begin(), touched.end());
    keys.clear();
    vals.clear();
    for (std::uint32_t key : touched) {
      keys.push_back(key);
      vals.push_back(acc[key]);
      acc[key] = 0;
      mark[key] = 0;
    }
    touched.clear();
  }
};

// A level's nodes' sparse entries: node n's in [start[n], start[n + 1]).
struct SparseLevel {
  std::vector<std::uint64_t> start;
  std::vector<std::uint32_t> key;
  std::vector<double> val;
  template <class Stream>
  void fields(Stream& s) {  // a checkpoint's copy
    s.field(start), s.field(key), s.field(val);
  }
  void append(const std::vector<std::uint32_t>& keys, const std::vector<double>& vals) {
    if (start.empty()) start.assign(1, 0);
    key.insert(key.end(), keys.begin(), keys.end());
    val.insert(val.end(), vals.begin(), vals.end());
    start.push_back(key.size());
  }
  double bytes() const { return static_cast<double>(key.size()) * (sizeof(std::uint32_t) + sizeof(double)); }
  void release() { *this = SparseLevel(); }
};

template <Dir D>
class PolicyExpectation : public BeliefInduction<D, PolicyExpectation<D>> {
  using Base = BeliefInduction<D, PolicyExpectation<D>>;
  friend Base;
  friend engine::LevelStore;  // the checkpoint hooks
  using Base::nA_;
  using Base::nO_;
  using Base::o_;
  using Base::S_;
  using Base::u_;

 public:
  static constexpr bool carries_masses = true;
  struct Result : engine::PassResult {  // value: W_0(F_root), nats
    std::vector<double> score;     // gradient: A_{q,a} = sum_y P(y) h(y) N_{q,a}(y), nats, [q * |A| + a]
    std::vector<double> pairs;     // Hessian: B_ij = sum_y P(y) h(y) N_i(y) N_j(y), nats, D x D full
    std::vector<double> residual;  // posterior: sum_{y_{0:t}} R_k(P(., y_{0:t})), [t * |S0| + k]
  };

  PolicyExpectation(const Model& m, const Policy& policy, const BoundsOptions& o, bool report)
      : Base(m, o, report, "bounds mode's enumeration"), policy_(policy),
        pi_(policy_probability_bounds(policy, D == Dir::Down ? -1 : D == Dir::Up ? 1 : 0)),
        grad_(o.gradient || o.hessian), hess_(o.hessian), post_(o.posterior), mass_(grad_ || post_ || o.frontier),
        dim_(static_cast<std::size_t>(policy.n_memory()) * nA_) {
    if (post_) resid_.resize(static_cast<std::size_t>(o.horizon + 1) * S_);
    if (grad_) {
      score_.resize(dim_);
      count_acc_.resize(dim_);
    }
    if (hess_) {
      if (dim_ > 65535) throw WorkRefused("bounds mode's Hessian keys parameter pairs in 32 bits: over 65535 parameters");
      pair_sums_.resize(dim_ * dim_);
      pair_acc_.resize(dim_ * dim_);
      g_acc_.resize(dim_);
      const double budget = o.max_memory > 0 ? o.max_memory : default_max_memory();
      pair_budget_bytes_ = budget / 2;  // the two passes run side by side
    }
    const std::size_t levels = o.frontier ? 1 : static_cast<std::size_t>(std::max(o.horizon, 1));  // a frontier grows
    mass_of_.resize(levels);
    counts_.resize(levels);
    pairs_.resize(levels);
  }

  // Bounds at any horizon (frontier.hpp): this pass's levels' bounds.
  engine::FrontierPass run_frontier() { return this->induce_frontier(); }

  Result run() {
    Result res;
    static_cast<engine::PassResult&>(res) = this->induce();
    res.score = score_.sums(this->channel(), this->spread());
    res.pairs = pair_sums_.sums(this->channel(), this->spread());
    res.residual = resid_.sums(this->channel(), this->spread());
    return res;
  }

 private:
  const Policy& policy_;
  std::vector<double> pi_;  // [q * nA + a]: pi(a | q) rounded with D
  bool grad_, hess_, post_, mass_;
  std::size_t dim_;  // parameters: |Q| |A|
  BlockSums score_;  // gradient: A_{q,a}
  BlockSums pair_sums_;  // Hessian: B_ij, [i * dim + j]
  BlockSums resid_;  // posterior: R sums per (step, type)
  // Per level t and node n: the mass K = sum over the node's histories h of kappa_h
  // (F_h ~ kappa_h g), the count masses C_{q,a} = sum_h kappa_h N_{q,a}(h) (key q * |A| + a)
  // and, for the Hessian, the pair masses D_ij = sum_h kappa_h N_i(h) N_j(h) for i <= j (key
  // i * dim + j).
  std::vector<std::vector<double>> mass_of_;
  std::vector<SparseLevel> counts_, pairs_;
  // the node being built: its mass, count and pair masses (merged from its members), then
  // finished (node_keys_ ...; node_pkeys_ ...: at step T-1 kept for node_value)
  double node_mass_ = 0;
  SparseSums count_acc_, pair_acc_;
  std::vector<std::uint32_t> node_keys_, node_pkeys_;
  std::vector<double> node_vals_, node_pvals_;
  // a node of step T-1: its leaves' sums g (no kappa), the counts of the last two steps
  // weighted by the completions' values
  SparseSums g_acc_;
  std::vector<std::uint32_t> g_keys_;
  std::vector<double> g_vals_;
  double pair_budget_bytes_ = 0;

  double prob(std::uint32_t q, int a) const { return pi_[static_cast<std::size_t>(q) * nA_ + a]; }

  // the rule: the policy's actions and memory, the expectation
  bool acts(std::uint32_t q, int a) const { return prob(q, a) > 0; }
  std::uint32_t next(std::uint32_t q, int o) const { return static_cast<std::uint32_t>(policy_.next[q][o]); }
  double combine(std::uint32_t q, const std::vector<double>& per_action, int* /*choice*/) const {
    double sum = 0;
    for (int a = 0; a < nA_; ++a) sum += prob(q, a) * per_action[a];
    return sum;
  }
  bool keeps_vectors() const { return false; }
  bool keeps_levels() const { return false; }

  // Posterior: the expected posterior of the true type k at step t is
  //   E[P(S0 = k | Y_{0:t}) | S0 = k] = 1 - sum_{y_{0:t}} R_k(u_y) / P(S0 = k),
  //   R_k(u) = u_k v / (u_k + v),  v = sum_{j != k} u_j,
  // since u_k^2 / |u| = u_k - R_k(u). R_k is concave, homogeneous and nondecreasing, so the two
  // passes bound its sum like H. Adds weight * sum_a pi(a|q) sum_o R_k(u_{a,o}) for u_ as filled.
  void add_residual(int t, double weight, std::uint32_t q) {
    for (int a = 0; a < nA_; ++a) {
      if (!acts(q, a)) continue;
      const double w = weight * prob(q, a);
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
  void node_residual(const BeliefLevel& L, std::size_t n, int t, double mass, std::uint32_t q) {
    for (std::uint64_t k = L.start[n]; k < L.start[n + 1]; ++k) this->touch(L.idx[k], L.val[k]);
    this->fill_u();
    add_residual(t, mass, q);
    this->clear_f();
  }

  std::uint32_t pair_key(std::size_t i, std::size_t j) const {  // the pair {i, j}, either order
    return static_cast<std::uint32_t>(i <= j ? i * dim_ + j : j * dim_ + i);
  }
  // B_ij += v and B_ji += v for i != j; B_ii += v
  void b_add(std::size_t i, std::size_t j, double v) {
    pair_sums_.add(i * dim_ + j, v);
    if (i != j) pair_sums_.add(j * dim_ + i, v);
  }

  // the masses carried along the histories, from the root
  void start(const BeliefLevel& root) {
    mass_of_[0].assign(1, 1.0);
    counts_[0].start.assign(2, 0);  // the root: no counts, no pairs
    pairs_[0].start.assign(2, 0);
    node_pkeys_.clear();
    node_pvals_.clear();
    node_mass_ = 0;         // level 1's first node starts from 0
    last_node_mass_ = 1.0;  // horizon 1: the root's leaves
    node_keys_.clear();
    node_vals_.clear();
    if (post_) node_residual(root, 0, 0, 1.0, 0);
  }
  void root_leaf(int) {
    if (post_) add_residual(0, 1.0, 0);  // u_ as the leaf filled it
    if (grad_)
      for (int a = 0; a < nA_; ++a) score_.add(a, pi_[a] * this->leaf_action_[a]);
    if (hess_)  // one visit of (0, a): N N^T = e_a e_a^T
      for (int a = 0; a < nA_; ++a) b_add(a, a, pi_[a] * this->leaf_action_[a]);
  }
  // The child's histories: the parent's, times pi(a | q_parent) c, one more visit of (q_parent, a).
  // The terms go to a sink, in order, as sink.add(kind, key, v): kMass into the node's mass,
  // kCount into its count masses, kPair into its pair masses (add_term).
  static constexpr std::uint8_t kMass = 0, kCount = 1, kPair = 2;
  template <class Sink>
  void member_terms(int t, const BeliefLevel& cur, std::size_t parent, int ao, double c, Sink& sink) {
    if (!mass_) return;
    const std::uint32_t key = cur.q[parent] * static_cast<std::uint32_t>(nA_) + ao / nO_;
    const double step = pi_[key] * c;
    const double kp = mass_of_[t][parent] * step;
    sink.add(kMass, 0, kp);
    const SparseLevel& C = counts_[t];
    if (grad_) {
      for (std::uint64_t e = C.start[parent]; e < C.start[parent + 1]; ++e) sink.add(kCount, C.key[e], C.val[e] * step);
      sink.add(kCount, key, kp);
    }
    if (hess_) {  // D' = step (D + e_k C^T + C e_k^T + K e_k e_k^T), k = key, from the parent's D, C, K
      const SparseLevel& P = pairs_[t];
      for (std::uint64_t e = P.start[parent]; e < P.start[parent + 1]; ++e) sink.add(kPair, P.key[e], P.val[e] * step);
      for (std::uint64_t e = C.start[parent]; e < C.start[parent + 1]; ++e) {
        const double v = C.val[e] * step;
        sink.add(kPair, pair_key(C.key[e], key), C.key[e] == key ? 2 * v : v);
      }
      sink.add(kPair, pair_key(key, key), kp);
    }
  }
  void add_term(std::uint8_t kind, std::uint32_t key, double v) {
    if (kind == kMass)
      node_mass_ += v;
    else if (kind == kCount)
      count_acc_.add(key, v);
    else
      pair_acc_.add(key, v);
  }
  // Node `first` of level t (the merged members' sums done): its count masses collected, its
  // mass and counts stored for its children (not for the last level's, whose children are
  // leaves), and its own posterior residual.
  void node_done(int t, const BeliefLevel& into, std::size_t first, std::uint32_t q, bool last) {
    const double mass = node_mass_;
    if (mass_of_.size() <= static_cast<std::size_t>(t)) {  // a frontier run grows level by level
      mass_of_.resize(t + 1);
      counts_.resize(t + 1);
      pairs_.resize(t + 1);
    }
    score_.enter(this->unit_), pair_sums_.enter(this->unit_), resid_.enter(this->unit_);
    if (grad_) {
      count_acc_.take_sorted(node_keys_, node_vals_);
      if (!last) counts_[t].append(node_keys_, node_vals_);
    }
    if (hess_) {
      pair_acc_.take_sorted(node_pkeys_, node_pvals_);
      if (!last) {
        pairs_[t].append(node_pkeys_, node_pvals_);
        check_pair_memory(t);
      }
    }
    if (mass_ && !last) mass_of_[t].push_back(mass);
    if (post_) node_residual(into, first, t, mass, q);
    node_mass_ = 0;  // the next node's members start from 0
    last_node_mass_ = mass;
  }
  double last_node_mass_ = 1.0;  // the mass of the node whose leaves are being evaluated

  // A node of step T-1 (mass K, count masses C) adds to A_{q,a} what its histories'
  // completions contribute: C V plus K times the counts of the last two steps,
  //   A_{q_n, a}  += K pi(a | q_n) sum_o W_T(f_{a,o}),
  //   A_{q', a''} += K pi(a | q_n) pi(a'' | q') S_{a''}(f_{a,o}),  q' = next(q_n, o),
  // with S_{a''} the leaf's sum over its last observation under action a''.
  void leaf_done(std::uint32_t q, int a, std::uint32_t q2, double, double w) {
    const double mass = last_node_mass_;
    if (post_) add_residual(o_.horizon, mass * prob(q, a), q2);  // u_ as the leaf filled it
    if (grad_) {
      const double k = mass * prob(q, a);
      score_.add(static_cast<std::size_t>(q) * nA_ + a, k * w);
      for (int a2 = 0; a2 < nA_; ++a2)
        score_.add(static_cast<std::size_t>(q2) * nA_ + a2, k * prob(q2, a2) * this->leaf_action_[a2]);
    }
    if (hess_) {
      // completions (a, o, a2) with weight pi(a|q) pi(a2|q2) S_a2 and counts e = e_1 + e_2,
      // e_1 = (q, a), e_2 = (q2, a2): K e e^T into B, and e into the node's g (for C g^T)
      const std::size_t e1 = static_cast<std::size_t>(q) * nA_ + a;
      const double pa = prob(q, a), k = mass * pa;
      b_add(e1, e1, k * w);
      g_acc_.add(static_cast<std::uint32_t>(e1), pa * w);
      for (int a2 = 0; a2 < nA_; ++a2) {
        const double s = prob(q2, a2) * this->leaf_action_[a2];
        if (s == 0) continue;
        const std::size_t e2 = static_cast<std::size_t>(q2) * nA_ + a2;
        const double x = k * s;
        b_add(e1, e2, e1 == e2 ? 2 * x : x);  // e_1 e_2^T + e_2 e_1^T
        b_add(e2, e2, x);
        g_acc_.add(static_cast<std::uint32_t>(e2), pa * s);
      }
    }
  }
  void node_value(std::uint32_t, int, double v, const std::vector<int>&) {
    if (!grad_) return;
    for (std::size_t e = 0; e < node_keys_.size(); ++e) score_.add(node_keys_[e], node_vals_[e] * v);
    score_.end_node();
    if (!hess_) return;
    // B += D v + C g^T + g C^T: the histories' pairs times the completions' value, and their
    // counts times the completions' last two counts
    for (std::size_t e = 0; e < node_pkeys_.size(); ++e)
      b_add(node_pkeys_[e] / dim_, node_pkeys_[e] % dim_, node_pvals_[e] * v);
    g_acc_.take_sorted(g_keys_, g_vals_);
    for (std::size_t f = 0; f < g_keys_.size(); ++f)
      for (std::size_t e = 0; e < node_keys_.size(); ++e) {
        const double x = node_vals_[e] * g_vals_[f];
        pair_sums_.add(static_cast<std::size_t>(node_keys_[e]) * dim_ + g_keys_[f], x);
        pair_sums_.add(static_cast<std::size_t>(g_keys_[f]) * dim_ + node_keys_[e], x);
      }
    pair_sums_.end_node();
  }
  double node_mass(int t, std::size_t n) const { return mass_of_[t][n]; }
  // level t's children are built: its masses are no longer needed
  void release(int t) {
    std::vector<double>().swap(mass_of_[t]);
    counts_[t].release();
    pairs_[t].release();
  }

  // The pair masses stored (level t and its parents' level t - 1, the two alive) held to the
  // memory budget.
  void check_pair_memory(int t) const {
    const double held = pairs_[t].bytes() + (t > 0 ? pairs_[t - 1].bytes() : 0.0);
    if (held <= pair_budget_bytes_) return;
    std::ostringstream msg;
    msg << "bounds mode's Hessian at horizon " << o_.horizon << " needs more than "
        << static_cast<long long>(pair_budget_bytes_ / 1048576) << " MiB of parameter-pair masses per pass by step " << t
        << " (" << pairs_[t].key.size() << " pairs so far), over {max_memory}; drop {hessian}, lower the horizon, use a "
        << "smaller memory K, or raise {max_memory}";
    throw WorkRefused(msg.str());
  }
  // per-level checkpoints: the sums so far and the masses of the newest level's nodes
  std::string signature() const {
    return std::string("policy with ") + std::to_string(policy_.n_memory()) + " memory states" + (grad_ ? ", gradient" : "") +
           (hess_ ? ", Hessian" : "") + (post_ ? ", posterior" : "");
  }
  std::uint32_t memory_states() const { return static_cast<std::uint32_t>(policy_.n_memory()); }
  template <class Stream>
  void fields(Stream& s) {
    score_.fields(s), pair_sums_.fields(s), resid_.fields(s);
    for (std::size_t t = 0; t < mass_of_.size(); ++t) {
      s.field(mass_of_[t]);
      counts_[t].fields(s), pairs_[t].fields(s);
    }
  }
  // The sums of the sizes they were made with; the newest level's masses, counts and pairs, one
  // per node, keyed within the parameters, unless it is the last (whose nodes keep none).
  bool state_fits(int built) const {
    if (!score_.fits(grad_ ? dim_ : 0) || !pair_sums_.fits(hess_ ? dim_ * dim_ : 0) ||
        !resid_.fits(post_ ? static_cast<std::size_t>(o_.horizon + 1) * S_ : 0))
      return false;
    if (built == o_.horizon - 1) return true;
    const std::size_t n = this->levels_[built].n();
    auto fits = [n](const SparseLevel& L, std::size_t keys) {
      if (!engine::offsets_fit(L.start, n, L.key.size()) || L.val.size() != L.key.size()) return false;
      if (!engine::values_within(L.val, -engine::kAnyFinite, engine::kAnyFinite)) return false;
      for (std::uint32_t key : L.key)
        if (key >= keys) return false;
      return true;
    };
    if (mass_ && (mass_of_[built].size() != n || !engine::values_within(mass_of_[built], 0.0, 2.0))) return false;
    if (grad_ && !fits(counts_[built], dim_)) return false;
    if (hess_ && !fits(pairs_[built], dim_ * dim_)) return false;
    return true;
  }
};

// The Hessian's enclosure, D x D, from its upper triangle: bounds(i, j) for i <= j gives
// (lower, upper), mirrored to (j, i) (the Hessian is symmetric, and B is summed once per pair).
template <class Bounds>
void mirrored_hessian(std::size_t D, Bounds&& bounds, BoundsResult& res) {
  res.hessian_lower.assign(D * D, 0.0);
  res.hessian_upper.assign(D * D, 0.0);
  for (std::size_t i = 0; i < D; ++i)
    for (std::size_t j = i; j < D; ++j) {
      const auto [lo, hi] = bounds(i, j);
      res.hessian_lower[i * D + j] = res.hessian_lower[j * D + i] = lo;
      res.hessian_upper[i * D + j] = res.hessian_upper[j * D + i] = hi;
    }
}

// The gradient and the Hessian from the passes' A and B (score_identity.hpp), in double intervals
// [lower pass, upper pass] with pi(a|q) in [rounded down, rounded up]; then to bits.
void derivative_enclosures(const Policy& p, const BoundsOptions& o, const std::vector<double>& a_lo,
                           const std::vector<double>& a_hi, const std::vector<double>& b_lo, const std::vector<double>& b_hi,
                           BoundsResult& res) {
  const DInterval::Protector upward;
  auto hull = [](double lo, double hi) {
    engine::check_passes_ordered(lo, hi);
    return DInterval(lo, hi);
  };
  const std::vector<double> pi_lo = policy_probability_bounds(p, -1), pi_hi = policy_probability_bounds(p, 1);
  const std::size_t D = a_lo.size();
  std::vector<DInterval> pi(D), a(D), b;
  for (std::size_t i = 0; i < D; ++i) {
    pi[i] = hull(pi_lo[i], pi_hi[i]);
    a[i] = hull(a_lo[i], a_hi[i]);
  }
  if (o.hessian) {
    b.resize(D * D);
    for (std::size_t k = 0; k < D * D; ++k) b[k] = hull(b_lo[k], b_hi[k]);
  }
  engine::score_derivatives(pi, p.n_actions, a, o.hessian ? &b : nullptr);
  const LogTable& t = log_table();
  const DInterval scale = o.log2 ? DInterval(t.inv_ln2_lo, t.inv_ln2_hi) : DInterval(1);
  for (std::size_t i = 0; i < D; ++i) {
    const DInterval g = a[i] * scale;
    res.gradient_lower.push_back(g.inf());
    res.gradient_upper.push_back(g.sup());
  }
  if (!o.hessian) return;
  mirrored_hessian(D, [&](std::size_t i, std::size_t j) {
    const DInterval h = b[i * D + j] * scale;
    return std::make_pair(h.inf(), h.sup());
  }, res);
}

// E[P(S0 = k | Y_{0:t}) | S0 = k] = 1 - residual / P(S0 = k): the lower end from the largest
// residual and the smallest prior, and back.
void posterior_enclosure(const Model& m, const std::vector<double>& lower, const std::vector<double>& upper,
                         BoundsResult& res) {
  const std::size_t S = m.initial_support.size();
  for (std::size_t i = 0; i < lower.size(); ++i) {
    const Rational& prior = m.initial[m.initial_support[i % S]];
    double worst, best, lo, hi;
    {
      RoundingScope up(Dir::Up);
      worst = upper[i] / round_rational(prior, Dir::Down);
    }
    {
      RoundingScope down(Dir::Down);
      best = lower[i] / round_rational(prior, Dir::Up);
      lo = 1.0 - worst;
    }
    {
      RoundingScope up(Dir::Up);
      hi = 1.0 - best;
    }
    res.posterior_lower.push_back(std::max(lo, 0.0));
    res.posterior_upper.push_back(std::min(hi, 1.0));
  }
}

// The uncertified pass's gradient and posteriors (rounded to nearest).
void nearest_extras(const Model& m, const Policy& p, const BoundsOptions& o,
                    const typename PolicyExpectation<Dir::Nearest>::Result& r, BoundsResult& res) {
  if (o.posterior) {
    const std::size_t S = m.initial_support.size();
    for (std::size_t i = 0; i < r.residual.size(); ++i) {
      const double e = 1.0 - r.residual[i] / m.initial[m.initial_support[i % S]].convert_to<double>();
      res.posterior_lower.push_back(e);
      res.posterior_upper.push_back(e);
    }
  }
  if (o.gradient || o.hessian) {
    const std::vector<double> pi = policy_probability_bounds(p, 0);
    std::vector<double> a = r.score, b = r.pairs;
    engine::score_derivatives(pi, p.n_actions, a, o.hessian ? &b : nullptr);
    const double scale = o.log2 ? 1 / std::log(2.0) : 1.0;
    for (double g : a) {
      res.gradient_lower.push_back(g * scale);
      res.gradient_upper.push_back(g * scale);
    }
    if (o.hessian) {
      const std::size_t D = a.size();
      mirrored_hessian(D, [&](std::size_t i, std::size_t j) { return std::make_pair(b[i * D + j] * scale, b[i * D + j] * scale); }, res);
    }
  }
}

}  // namespace

BoundsResult bounds_policy_entropy(const Model& m, const Policy& p, const BoundsOptions& o) {
  if (p.n_obs != m.n_obs() || p.n_actions != m.n_actions()) throw InputError("", "", "policy was read for a different model");
  if (o.frontier)
    return engine::run_frontier(m, o, [&](auto dir, bool report) {
      return PolicyExpectation<decltype(dir)::value>(m, p, o, report).run_frontier();
    });
  return engine::run_passes(
      m, o, [&](auto dir, bool report) { return PolicyExpectation<decltype(dir)::value>(m, p, o, report).run(); },
      [&](const auto& r, BoundsResult& res) { nearest_extras(m, p, o, r, res); },
      [&](const auto& lower, const auto& upper, BoundsResult& res) {
        if (o.gradient || o.hessian) derivative_enclosures(p, o, lower.score, upper.score, lower.pairs, upper.pairs, res);
        if (o.posterior) posterior_enclosure(m, lower.residual, upper.residual, res);
      });
}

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

}  // namespace apx

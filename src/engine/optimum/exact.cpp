// Backward induction over beliefs for the best observation-based policy (see optimum.hpp).
#include "apx/engine/optimum.hpp"
#include "apx/common/hash.hpp"

#include <chrono>
#include <cmath>
#include <nlohmann/json.hpp>
#include <sstream>
#include <unordered_map>

#include "apx/engine/bounds.hpp"
#include "apx/engine/engine.hpp"
#include "apx/common/error.hpp"
#include "apx/numbers/log.hpp"
#include "apx/numbers/traits.hpp"
#include "apx/runtime/projection.hpp"

namespace apx {

namespace {
// Exact mode: rational beliefs, MPFI values (the interval and double modes are bounds_optimum,
// in src/engine/optimum/bounds.cpp, reached through optimize_directed below).
// Beliefs merge by their exact rational vectors.
struct BeliefHash {
  std::size_t operator()(const std::vector<Rational>& k) const {
    std::size_t h = 0;
    for (const auto& x : k) h = hash::fnv_step(h, rational_hash(x));
    return h;
  }
};

class Induction {
 public:
  using B = Rational;  // beliefs and weights, exact
  using V = Mpfi;      // values: sums of -p log p, enclosed
  using VT = NumberTraits<Mpfi>;
  static double mid(const V& v) { return 0.5 * (VT::lower(v) + VT::upper(v)); }
  Induction(const Model& m, const OptimumOptions& o)
      : m_(m), o_(o), N_(m.n_states()), S_(static_cast<int>(m.initial_support.size())), nA_(m.n_actions()), nO_(m.n_obs()) {
    trans_ = sparse_transitions(m, [](const Rational& p) { return B(p); });  // the belief update uses T_a
    for (int x = 0; x < N_; ++x) {
      for (int a = 0; a < nA_; ++a)
        for (int ob = 0; ob < nO_; ++ob) emit_.push_back(B(m.emission[x][a][ob]));
    }
  }

  // progress: the levels' growth projects the rest (projection.hpp)
  LevelProjection progress_{1};
  std::chrono::steady_clock::time_point start_ = std::chrono::steady_clock::now();
  double previous_start = 0;
  double seconds() const { return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count(); }

  OptimumResult run() {
    auto t0 = std::chrono::steady_clock::now();
    const int T = o_.horizon;
    // forward: the reachable beliefs per level, and each node's children per (a, o)
    std::vector<B> b0(static_cast<std::size_t>(S_) * N_, B(0));
    for (int j = 0; j < S_; ++j) b0[j * N_ + m_.initial_support[j]] = B(m_.initial[m_.initial_support[j]]);
    levels_.resize(T + 1);
    levels_[0].beliefs.push_back(b0);
    OptimumResult res;
    progress_ = LevelProjection(T + 1);
    for (int t = 0; t <= T; ++t) expand_level(t, res);
    V opt = backward(res);
    if (o_.log2) opt = V(opt / log_two());
    res.optimum = enclosure_of(opt);
    res.arithmetic = "exact";
    extract_policy(res);
    res.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return res;
  }

 private:
  struct Edge;
  struct Level;

  // Level t's nodes' children per (a, o): merged by their exact beliefs into level t + 1, or, at
  // the last level, their posterior entropy as a leaf.
  void expand_level(int t, OptimumResult& res) {
    const int T = o_.horizon;
    const double level_start = seconds();
    if (t > 0) progress_.level_done(level_start - previous_start, static_cast<double>(levels_[t - 1].beliefs.size()));
    previous_start = level_start;
    Level& cur = levels_[t];
    res.beliefs_per_step.push_back(cur.beliefs.size());
    const bool last = t == T;
    std::unordered_map<std::vector<B>, int, BeliefHash> index;
    Level* next = last ? nullptr : &levels_[t + 1];
    cur.edges.resize(cur.beliefs.size() * nA_ * nO_);
    for (std::size_t n = 0; n < cur.beliefs.size(); ++n) {
      if ((n & 255) == 0) {
        throw_if_interrupted();
        if (o_.max_seconds > 0 && seconds() > o_.max_seconds)
          throw TimeLimitReached(time_limit_message("the exact induction", T, seconds(), o_.max_seconds));
        if (o_.progress) o_.progress(progress_.fraction(static_cast<double>(n) / cur.beliefs.size(), seconds() - level_start),
                                     "depth " + std::to_string(t));
      }
      for (int a = 0; a < nA_; ++a)
        for (int ob = 0; ob < nO_; ++ob) {
          Edge& e = cur.edges[(n * nA_ + a) * nO_ + ob];
          std::vector<B> u;
          if (!child(cur.beliefs[n], a, ob, last, e, u)) continue;  // o cannot follow a at this belief
          if (last) {
            e.leaf = posterior_entropy(u);
            e.child = 0;
            continue;
          }
          std::vector<B> key = u;
          auto it = index.find(key);
          if (it == index.end()) {
            it = index.emplace(std::move(key), static_cast<int>(next->beliefs.size())).first;
            for (const auto& x : u) res.work += static_cast<double>(NumberTraits<B>::bytes(x));
            next->beliefs.push_back(std::move(u));
            if (static_cast<double>(next->beliefs.size()) > o_.max_beliefs)
              throw too_many_beliefs("backward induction", T, t + 1, 0, false, o_.max_beliefs, "max_beliefs", false, t);
          }
          e.child = it->second;
        }
    }
  }

  // The belief after (a, o) from b, normalised, into u, and P(o | b, a) into e.weight; false
  // when o cannot follow a. At the last level the belief is the posterior after the emission
  // (no transition follows).
  bool child(const std::vector<B>& b, int a, int ob, bool last, Edge& e, std::vector<B>& u) const {
    u.assign(b.size(), B(0));
    B w(0);
    for (int j = 0; j < S_; ++j)
      for (int x = 0; x < N_; ++x) {
        const B& bx = b[j * N_ + x];
        if (bx == 0) continue;
        const B& ex = emit_[(x * nA_ + a) * nO_ + ob];
        if (ex == 0) continue;
        B v = bx * ex;
        w += v;
        if (last) {
          u[j * N_ + x] += v;
        } else {
          for (const auto& [y, p] : trans_[m_.transition_index(a)][x]) u[j * N_ + y] += v * p;
        }
      }
    if (w == 0) return false;
    e.weight = w;
    for (auto& x : u)
      if (x != 0) x /= w;
    return true;
  }

  // H(S0 | the posterior u), enclosed.
  V posterior_entropy(const std::vector<B>& u) const {
    V h = V(0);
    for (int j = 0; j < S_; ++j) {
      B pj(0);
      for (int x = 0; x < N_; ++x) pj += u[j * N_ + x];
      if (pj != 0) h -= mpfi_of(pj) * log_enclosure(pj, o_.precision_bits);
    }
    return h;
  }

  // V_T from the leaves, then V_t = min_a sum_o w V_{t+1}(child); the root's value.
  V backward(OptimumResult& res) {
    const int T = o_.horizon;
    std::vector<V> value_next;
    for (int t = T; t >= 0; --t) {
      Level& cur = levels_[t];
      std::vector<V> value(cur.beliefs.size());
      cur.choice.assign(cur.beliefs.size(), 0);
      for (std::size_t n = 0; n < cur.beliefs.size(); ++n) value[n] = node_value(cur, n, t == T, value_next, res);
      value_next.swap(value);
    }
    return value_next[0];
  }

  // Node n's value, min over actions, and its choice; the minimum lies in [min_a lower, upper of
  // the chosen]: widened to every rival's lower end (res.ties when a rival could be the minimum,
  // its enclosure meeting the chosen one's: an identical one too, as two actions of exactly the
  // same value give, so that either is optimal).
  V node_value(Level& cur, std::size_t n, bool last, const std::vector<V>& value_next, OptimumResult& res) {
    int best = -1;
    V best_v{};
    std::vector<V> per_action(nA_);
    for (int a = 0; a < nA_; ++a) {
      V sum = V(0);
      for (int ob = 0; ob < nO_; ++ob) {
        const Edge& e = cur.edges[(n * nA_ + a) * nO_ + ob];
        if (e.child < 0) continue;
        sum += mpfi_of(e.weight) * (last ? e.leaf : value_next[e.child]);
      }
      per_action[a] = sum;
      if (best < 0 || mid(sum) < mid(best_v)) {
        best = a;
        best_v = sum;
      }
    }
    double best_lo = VT::lower(best_v);
    V enclosed = best_v;
    for (int a = 0; a < nA_; ++a) {
      if (a == best) continue;
      if (VT::lower(per_action[a]) <= VT::upper(best_v)) {
        res.ties = true;
        if (VT::lower(per_action[a]) < best_lo) {
          best_lo = VT::lower(per_action[a]);
          mpfr_set(&enclosed.backend().data()->left, &per_action[a].backend().data()->left, MPFR_RNDD);
        }
      }
    }
    cur.choice[n] = best;
    return enclosed;
  }

  struct Edge {
    int child = -1;  // node at the next level (or 0 at the last level: a leaf); -1: P(o | b, a) = 0
    B weight{0};     // P(o | b, a)
    V leaf{};        // at the last level: H(S0 | the posterior)
  };
  struct Level {
    std::vector<std::vector<B>> beliefs;
    std::vector<Edge> edges;  // [(node * |A| + a) * |O| + o]
    std::vector<int> choice;  // the optimal action per node
  };

  static V log_two() { return log(Mpfi(2)); }

  // The optimal choices as a K = T policy, walked from the root along each node's choice.
  void extract_policy(OptimumResult& res) const {
    const int T = o_.horizon;
    OptimalPolicyBuilder p(m_, T);
    if (!p.fits()) return;  // too many histories to write; the optimum stands without the table
    // walk: (level t, node, memory state)
    std::vector<std::tuple<int, int, int>> stack{{0, 0, 0}};
    while (!stack.empty()) {
      auto [t, n, q] = stack.back();
      stack.pop_back();
      const int a = levels_[t].choice[n];
      p.choose(q, a);
      if (t == T) continue;
      for (int ob = 0; ob < nO_; ++ob) {
        const Edge& e = levels_[t].edges[(static_cast<std::size_t>(n) * nA_ + a) * nO_ + ob];
        if (e.child >= 0) stack.emplace_back(t + 1, e.child, p.next(q, ob));
      }
    }
    p.finish(res.policy, res.reachable);
  }

  const Model& m_;
  const OptimumOptions& o_;
  int N_, S_, nA_, nO_;
  SparseTransitions<B> trans_;  // [a or 0][x]: (y, P(y | x, a))
  std::vector<B> emit_;
  std::vector<Level> levels_;
};
}  // namespace

OptimalPolicyBuilder::OptimalPolicyBuilder(const Model& m, int horizon) {
  try {
    policy_ = empty_policy(m, horizon);
  } catch (const WorkRefused&) {
    return;
  }
  fits_ = true;
  policy_.param = Parameterization::Probabilities;
  policy_.file = "(optimal policy)";
  policy_.values.assign(policy_.n_memory(), std::vector<Rational>(m.n_actions(), Rational(0)));
  set_.assign(policy_.n_memory(), 0);
}

void OptimalPolicyBuilder::choose(int q, int a) {
  policy_.values[q][a] = 1;
  set_[q] = 1;
}

void OptimalPolicyBuilder::finish(Policy& policy, std::vector<char>& reachable) {
  for (int q = 0; q < policy_.n_memory(); ++q)
    if (!set_[q]) policy_.values[q][0] = 1;
  reachable = std::move(set_);
  policy = std::move(policy_);
}

// The infinite horizon's depth: the optimum at horizons 8, 16, ... up to 1024 until one does not
// fit; the horizon its refusal names as fitting, or the last that fitted.
int deepest_fitting_optimum(const Model& m, BoundsOptions b, std::vector<std::string>& notes) {
  b.progress = {};
  b.checkpoint = LevelCheckpoint();
  b.extract_policy = false;
  int fitted = 0;
  for (int h = 8; h <= 1024; h *= 2) {
    b.horizon = h;
    try {
      bounds_optimum(m, b);
      fitted = h;
    } catch (const BeliefsOverBudget& refused) {
      fitted = std::max(fitted, refused.fitting);
      break;
    }
  }
  notes.push_back("the infinite horizon: bounding the optimum from horizon " + std::to_string(fitted) +
                  ", the longest of 8, 16, ... 1024 that fits {max_beliefs} (docs/horizon.md)");
  return fitted;
}

OptimumResult optimize_directed(const Model& m, const OptimumOptions& o) {
  BoundsOptions b;
  b.horizon = o.horizon;
  b.certified = o.arithmetic == Arithmetic::Interval;
  b.log2 = o.log2;
  b.threads = o.threads;
  b.max_beliefs = o.max_beliefs;
  b.max_seconds = o.max_seconds;
  b.progress = o.progress;
  b.checkpoint = o.checkpoint;
  BoundsResult r;
  OptimumResult res;
  int depth = -1;  // past what fits: the horizon the optimum is bounded from
  if (o.horizon == kInfiniteHorizon) {
    depth = deepest_fitting_optimum(m, b, res.notes);
  } else {
    try {
      r = bounds_optimum(m, b);
    } catch (const BeliefsOverBudget& refused) {
      if (refused.fitting < 1) throw;
      depth = refused.fitting;
      res.notes.push_back(refused.raw() + "; bounding the optimum from horizon " + std::to_string(depth) +
                          " instead (docs/horizon.md)");
    }
  }
  if (depth >= 0) {
    // below: the genie's leaves (the lower pass); above: the optimum at `depth` (the upper pass),
    // which its policy attains at every longer horizon
    b.horizon = depth;
    b.checkpoint = LevelCheckpoint();
    b.genie_leaf = true;
    b.future_class = future_classes(m);
    r = bounds_optimum(m, b);
    if (!b.certified) {  // one pass to nearest: the genie's run gives the lower end, a plain one the upper
      b.genie_leaf = false;
      const double genie = r.lower;
      r = bounds_optimum(m, b);
      r.lower = genie;
    }
    res.bounded_from = depth;
  }
  res.arithmetic = b.certified ? "interval" : "double";
  res.optimum = enclosure_of_bounds(r.lower, r.upper);
  res.beliefs_per_step = std::move(r.nodes_per_step);
  res.leaves = r.leaves;
  res.policy = std::move(r.policy);
  res.reachable = std::move(r.reachable);
  res.table_rows = std::move(r.table_rows);
  res.exchanged_per_step = std::move(r.exchanged_per_step);
  res.seconds = r.seconds;
  return res;
}

OptimumResult optimize(const Model& m, const OptimumOptions& o) {
  if (o.horizon < 0) throw InputError("", "{horizon}", "horizon must be >= 0");
  if (o.horizon > kMaxHorizon && o.horizon != kInfiniteHorizon)
    throw WorkRefused("horizon over the limit of " + std::to_string(kMaxHorizon));
  if (o.arithmetic != Arithmetic::Exact) return optimize_directed(m, o);
  if (o.horizon == kInfiniteHorizon)
    throw InputError("", "{horizon}", "the exact induction needs a finite horizon",
                     "use {arithmetic interval}: certified bounds at the infinite horizon");
  const MpfiPrecision precision(o.precision_bits);
  return Induction(m, o).run();
}

OptimumResult optimize_auto(const Model& m, OptimumOptions o, const OptimumRequest& request) {
  if (request.auto_arithmetic) o.arithmetic = o.horizon == kInfiniteHorizon ? Arithmetic::Interval : Arithmetic::Exact;
  if (o.arithmetic == Arithmetic::Exact && o.horizon > 0) {
    // Rational beliefs grow in size as well as number: exact runs at short horizons project
    // the full one before it starts, in bytes.
    const CountProbe probe = probe_exact_optimum(m, o);
    const double work = probe.projected_work(o.horizon);
    std::ostringstream what;
    what.precision(2);
    what << "the exact induction at horizon " << o.horizon << " is projected to build " << work / 1e9
         << " GB of rational beliefs (from runs up to horizon " << probe.horizon() << "; "
         << estimate_text(probe.estimated_seconds(o.horizon)) << ")";
    auto note = [&](const std::string& text) {
      if (request.on_note) request.on_note(text);
    };
    if (request.auto_arithmetic && work > kOptimumExactWork) {
      note(what.str() + ", over auto's " + std::to_string(static_cast<long long>(kOptimumExactWork / 1e6)) +
           " MB; running the interval induction instead (certified; {arithmetic exact} to insist)");
      o.arithmetic = Arithmetic::Interval;
    } else if (!request.auto_arithmetic && work > kOptimumNoteWork) {
      note(what.str() + "; {arithmetic interval} is certified and far faster");
    }
  }
  try {
    return optimize(m, o);
  } catch (const BeliefsOverBudget& refused) {
    // auto's exact induction past the budget: the interval one, which bounds what does not fit
    if (!request.auto_arithmetic || o.arithmetic != Arithmetic::Exact) throw;
    if (request.on_note) request.on_note(refused.raw() + "; running the interval induction instead (certified)");
    o.arithmetic = Arithmetic::Interval;
    return optimize(m, o);
  }
}

CountProbe probe_exact_optimum(const Model& m, const OptimumOptions& o) {
  OptimumOptions c = o;
  c.arithmetic = Arithmetic::Exact;
  c.progress = {};
  c.max_seconds = 0;  // counts decide; the probe's horizons are bounded by their work
  return probe_counts(o.horizon, kOptimumProbeWork, [&](int h) {
    c.horizon = h;
    const OptimumResult r = optimize(m, c);
    double beliefs = 0;
    for (std::uint64_t b : r.beliefs_per_step) beliefs += static_cast<double>(b);
    return RunCounts{r.work, beliefs, r.seconds};
  });
}

MemoryOptimum best_deterministic_memory_policy(const Model& m, int memory, int horizon, double max_policies) {
  Policy p = empty_policy(m, memory);
  p.param = Parameterization::Probabilities;
  const int n = p.n_memory(), A = m.n_actions();
  double total = std::pow(static_cast<double>(A), n);
  if (total > max_policies) {
    std::ostringstream msg;
    msg << "memory K=" << memory << " has " << n << " memory states, so " << total
        << " deterministic policies, over the limit of " << max_policies << "; a smaller K or model fits";
    throw WorkRefused(msg.str());
  }
  MemoryOptimum best;
  best.memory = memory;
  EngineOptions o;
  o.horizon = horizon;
  o.arithmetic = Arithmetic::Exact;
  o.gradient = false;
  o.threads = 1;
  Rational best_upper;
  for (std::uint64_t code = 0; code < static_cast<std::uint64_t>(total); ++code) {
    throw_if_interrupted();
    p.values.assign(n, std::vector<Rational>(A, Rational(0)));
    std::uint64_t c = code;
    for (int q = 0; q < n; ++q, c /= static_cast<std::uint64_t>(A)) p.values[q][c % A] = 1;
    EngineResult r = evaluate(m, p, o);
    Rational upper = *parse_rational(r.entropy.upper);
    if (best.policies == 0 || upper < best_upper) {
      best_upper = upper;
      best.best = r.entropy;
      best.policy = p;
    }
    ++best.policies;
  }
  return best;
}

nlohmann::json optimal_policy_table(const OptimumResult& r, const Model& m) {
  nlohmann::json rows = nlohmann::json::array();
  if (r.policy.n_memory() == 0) {  // the walked rows
    for (const auto& [hist, a] : r.table_rows) {
      nlohmann::json h = nlohmann::json::array();
      for (int ob : hist) h.push_back(m.observations[ob]);
      rows.push_back({{"history", h}, {"action", m.actions[a]}});
    }
    return {{"format", "apx-optimal-policy/1"}, {"horizon", r.beliefs_per_step.empty() ? 0 : r.beliefs_per_step.size() - 1},
            {"rows", rows}};
  }
  const Policy& p = r.policy;
  for (int q = 0; q < p.n_memory(); ++q)
    for (int a = 0; a < p.n_actions; ++a)
      if (r.reachable[q] && p.values[q][a] == 1) {
        nlohmann::json h = nlohmann::json::array();
        for (int ob : p.histories[q]) h.push_back(m.observations[ob]);
        rows.push_back({{"history", h}, {"action", m.actions[a]}});
      }
  return {{"format", "apx-optimal-policy/1"}, {"horizon", static_cast<int>(p.memory)}, {"rows", rows}};
}

}  // namespace apx

// bounds_optimum: min over all observation-based policies of H(S0 | Y_{0:T}), by the belief
// induction of bounds_pass.hpp with the minimum over actions, and the optimal policy it chose
// (as a memory K = T policy when that fits, else as the rows of its table).
#include <algorithm>
#include <chrono>
#include <tuple>

#include "apx/bounds.hpp"
#include "bounds_pass.hpp"

namespace apx {

namespace {
using engine::BeliefInduction;
using engine::BeliefLevel;

template <Dir D>
class MinOverActions : public BeliefInduction<D, MinOverActions<D>> {
  using Base = BeliefInduction<D, MinOverActions<D>>;
  friend Base;
  using Base::levels_;
  using Base::nA_;
  using Base::nO_;
  using Base::o_;

 public:
  struct Result {
    double value = 0;  // nats
    std::vector<std::uint64_t> nodes_per_step;
    std::uint64_t leaves = 0;
    std::vector<std::uint64_t> exchanged;
    Policy policy;
    std::vector<char> reachable;
    std::vector<std::pair<std::vector<int>, int>> table_rows;  // walk: (history, action)
  };

  // extract: keep every level and return the choices as a K = T policy; else, when reporting,
  // walk them into table rows.
  MinOverActions(const Model& m, const BoundsOptions& o, bool report, bool extract)
      : Base(m, o, report), extract_(extract), count_last_(report && o.horizon > 0),
        walk_(report && !extract && o.extract_policy) {}

  Result run() {
    Result res;
    res.value = this->induce(res.nodes_per_step, res.leaves);
    res.exchanged = this->exchanged_per_step();
    if (o_.horizon == 0) {
      if (extract_) {
        res.policy = empty_policy(this->m_, 0);
        res.policy.param = Parameterization::Probabilities;
        res.policy.file = "(optimal policy)";
        res.policy.values.assign(1, std::vector<Rational>(nA_, Rational(0)));
        res.policy.values[0][root_choice_] = 1;
        res.reachable.assign(1, 1);
      }
      if (walk_) res.table_rows = {{{}, root_choice_}};
      return res;
    }
    if (this->spread()) {
      if (extract_) extract_policy_spread(res);
      if (walk_) walk_table_spread(res);
      return res;
    }
    if (extract_) extract_policy(res);
    if (walk_) walk_table(res);
    return res;
  }

 private:
  bool extract_, count_last_, walk_;
  int root_choice_ = 0;
  std::vector<std::uint64_t> last_keys_;    // the last step's merge keys (a count only)
  std::vector<std::uint8_t> leaf_choices_;  // walk: per node of step T-1 (in order) and o, the last action (255: none)

  // the rule: every action, one memory state, the minimum
  bool acts(std::uint32_t, int) const { return true; }
  std::uint32_t next(std::uint32_t, int) const { return 0; }
  double combine(std::uint32_t, const std::vector<double>& per_action, int* choice) const {
    double best = per_action[0];
    int best_a = 0;
    for (int a = 1; a < nA_; ++a)
      if (per_action[a] < best) {
        best = per_action[a];
        best_a = a;
      }
    if (choice) *choice = best_a;
    return best;
  }
  bool keeps_vectors() const { return extract_; }
  bool keeps_levels() const { return extract_ || walk_; }

  // the hooks
  void start(const BeliefLevel&) {}
  void root_leaf(int choice) { root_choice_ = choice; }
  void member(int, const BeliefLevel&, std::size_t, int, double) {}
  void member_out(int, const BeliefLevel&, std::size_t, int, double, ranks::Bytes&) {}
  void member_in(const unsigned char*, const unsigned char*) {}
  void node_done(int, const BeliefLevel&, std::size_t, std::uint32_t, bool) {}
  void leaf_done(std::uint32_t, int, std::uint32_t q2, double c, double) {
    if (count_last_) last_keys_.push_back(this->key_hash(c, q2));
  }
  void node_value(std::uint32_t, int ch, double, const std::vector<int>& last_choice) {
    if (walk_)
      for (int ob = 0; ob < nO_; ++ob)
        leaf_choices_.push_back(static_cast<std::uint8_t>(last_choice[ch * nO_ + ob] < 0 ? 255 : last_choice[ch * nO_ + ob]));
  }
  void release(int) {}

  // per-level checkpoints: the last step's keys and choices (made while its nodes are)
  std::string signature() const { return extract_ ? "optimum, its policy kept" : walk_ ? "optimum, its table walked" : "optimum"; }
  std::uint32_t memory_states() const { return 1; }
  template <class Stream>
  void fields(Stream& s) {
    s.field(last_keys_), s.field(leaf_choices_);
  }
  bool state_fits(int built) const {
    const bool last = built == o_.horizon - 1;
    const std::size_t choices = walk_ && last ? levels_[built].n() * static_cast<std::size_t>(nO_) : 0;
    if (leaf_choices_.size() != choices) return false;
    for (std::uint8_t c : leaf_choices_)
      if (c >= nA_ && c != 255) return false;
    return true;
  }
  void forward_done(std::vector<std::uint64_t>& nodes_per_step) {
    if (!count_last_) return;  // the last step's distinct beliefs, by their merge keys' hashes
    nodes_per_step.push_back(this->distinct_over_ranks(last_keys_));
  }

  // The optimal policy's rows, history -> action, for the histories that occur under it: the walk
  // follows the chosen action's edges, and the last step's choices were kept per (node, o).
  void walk_table(Result& res) {
    std::vector<std::pair<std::vector<int>, int>> rows;
    std::vector<std::tuple<int, std::size_t, std::vector<int>>> stack{{0, 0, {}}};
    while (!stack.empty()) {
      const auto item = std::move(stack.back());
      stack.pop_back();
      if (rows.size() > kMaxRows) return;  // too many to write (checked again at the end)
      const int t = std::get<0>(item);
      walk_node(t, std::get<1>(item), std::get<2>(item), rows,
                [&](std::uint64_t child, std::vector<int>&& h2) { stack.emplace_back(t + 1, child, std::move(h2)); });
    }
    if (rows.size() > kMaxRows) return;
    std::sort(rows.begin(), rows.end());
    res.table_rows = std::move(rows);
  }
  static constexpr std::size_t kMaxRows = 1000000;

  // One node of the table's walk: its row, and at step T-1 its last observations' rows; the
  // histories that go on under its choice to follow(child, history) (level t + 1's index).
  template <class Follow>
  void walk_node(int t, std::size_t n, const std::vector<int>& h, std::vector<std::pair<std::vector<int>, int>>& rows,
                 Follow&& follow) const {
    const BeliefLevel& L = levels_[t];
    const int a = L.choice[n];
    rows.emplace_back(h, a);
    if (t == o_.horizon - 1) {
      for (int ob = 0; ob < nO_; ++ob) {
        const std::uint8_t last = leaf_choices_[n * static_cast<std::size_t>(nO_) + ob];
        if (last == 255) continue;
        auto h2 = h;
        h2.push_back(ob);
        rows.emplace_back(std::move(h2), last);
      }
      return;
    }
    for (std::uint64_t e = L.edge_start[n]; e < L.edge_start[n + 1]; ++e)
      if (L.edge_ao[e] / nO_ == a) {
        auto h2 = h;
        h2.push_back(L.edge_ao[e] % nO_);
        follow(L.edge_child[e], std::move(h2));
      }
  }

  // walk_table over ranks, level by level: each rank's rows, gathered on rank 0 and sorted there
  // (the same set as one process's walk; the other ranks keep none). Stopped on every rank alike
  // once the rows pass kMaxRows.
  void walk_table_spread(Result& res) {
    const int T = o_.horizon;
    std::vector<std::pair<std::vector<int>, int>> rows;
    std::vector<std::pair<std::uint64_t, std::vector<int>>> next;
    if (this->me_ == 0) next.emplace_back(0, std::vector<int>());
    std::uint64_t total = 0;
    for (int t = 0; t < T; ++t) {
      const auto here = this->route(t, next);
      next.clear();
      const std::size_t before = rows.size();
      for (const auto& item : here)
        walk_node(t, item.first, item.second, rows,
                  [&](std::uint64_t child, std::vector<int>&& h2) { next.emplace_back(child, std::move(h2)); });
      total += ranks::sum(this->channel(), rows.size() - before);
      if (total > kMaxRows) return;
    }
    ranks::Bytes mine;
    for (const auto& [h, a] : rows) {
      this->put(mine, static_cast<std::uint32_t>(h.size()));
      for (int v : h) this->put(mine, static_cast<std::int32_t>(v));
      this->put(mine, static_cast<std::int32_t>(a));
    }
    rows.clear();
    for (const ranks::Bytes& b : ranks::gather(this->channel(), mine))
      for (const unsigned char* p = b.data(); p < b.data() + b.size();) {
        std::vector<int> h(this->template take<std::uint32_t>(p));
        for (int& v : h) v = this->template take<std::int32_t>(p);
        const int a = this->template take<std::int32_t>(p);
        rows.emplace_back(std::move(h), a);
      }
    std::sort(rows.begin(), rows.end());
    res.table_rows = std::move(rows);
  }

  // extract_policy over ranks, level by level: each rank's (memory state, action) choices,
  // gathered on rank 0, which alone holds the policy.
  void extract_policy_spread(Result& res) {
    const int T = o_.horizon;
    Policy p;
    bool fits = true;
    try {
      p = empty_policy(this->m_, T);
    } catch (const WorkRefused&) {
      fits = false;
    }
    if (!fits) return;  // alike on every rank
    std::vector<std::pair<std::uint64_t, std::vector<int>>> next;
    if (this->me_ == 0) next.emplace_back(0, std::vector<int>{0});
    ranks::Bytes chosen;  // (q, a) pairs
    auto choose = [&](int q, int a) { this->put(chosen, static_cast<std::int32_t>(q)), this->put(chosen, static_cast<std::int32_t>(a)); };
    for (int t = 0; t < T; ++t) {
      const auto here = this->route(t, next);
      next.clear();
      const BeliefLevel& L = levels_[t];
      for (const auto& [n, item] : here) {
        const int q = item[0];
        const int a = L.choice[n];
        choose(q, a);
        if (t == T - 1) {
          for (int ob = 0; ob < nO_; ++ob) {
            if (this->child(L, n, a * nO_ + ob) > 0) {
              int a_last = 0;
              this->leaf(0, &a_last);
              choose(p.next[q][ob], a_last);
            }
            this->clear_f();
          }
          continue;
        }
        for (std::uint64_t e = L.edge_start[n]; e < L.edge_start[n + 1]; ++e)
          if (L.edge_ao[e] / nO_ == a) next.emplace_back(L.edge_child[e], std::vector<int>{p.next[q][L.edge_ao[e] % nO_]});
      }
    }
    const std::vector<ranks::Bytes> all = ranks::gather(this->channel(), chosen);
    if (this->me_ != 0) return;
    p.param = Parameterization::Probabilities;
    p.file = "(optimal policy)";
    p.values.assign(p.n_memory(), std::vector<Rational>(nA_, Rational(0)));
    std::vector<char> set(p.n_memory(), 0);
    for (const ranks::Bytes& b : all)
      for (const unsigned char* c = b.data(); c < b.data() + b.size();) {
        const int q = this->template take<std::int32_t>(c);
        const int a = this->template take<std::int32_t>(c);
        p.values[q][a] = 1;
        set[q] = 1;
      }
    for (int q = 0; q < p.n_memory(); ++q)
      if (!set[q]) p.values[q][0] = 1;
    res.reachable = std::move(set);
    res.policy = std::move(p);
  }

  // The upper pass's choices as a K = T policy (each merged node's choice serves all its
  // histories, and by monotonicity its value stays below the node's upper bound).
  void extract_policy(Result& res) {
    const int T = o_.horizon;
    Policy p;
    try {
      p = empty_policy(this->m_, T);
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
      const BeliefLevel& L = levels_[t];
      const int a = L.choice[n];
      p.values[q][a] = 1;
      set[q] = 1;
      if (t == T - 1) {
        for (int ob = 0; ob < nO_; ++ob) {
          if (this->child(L, n, a * nO_ + ob) > 0) {
            int a_last = 0;
            this->leaf(0, &a_last);
            const int q2 = p.next[q][ob];
            p.values[q2][a_last] = 1;
            set[q2] = 1;
          }
          this->clear_f();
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
};

}  // namespace

namespace {
BoundsResult optimum(const Model& m, const BoundsOptions& o) {
  engine::check_bounds_request(m, o);
  const auto t0 = std::chrono::steady_clock::now();
  BoundsResult res;
  // keep every level for the policy table only when the table fits (memory K = T)
  double histories = 0, power = 1;
  for (int t = 0; t <= o.horizon && histories <= o.max_policy_histories; ++t, power *= m.n_obs()) histories += power;
  const bool extract = o.extract_policy && histories <= o.max_policy_histories;
  auto finish = [&](auto& r) {
    res.table_rows = std::move(r.table_rows);
    res.nodes_per_step = r.nodes_per_step;
    res.leaves = r.leaves;
    res.policy = std::move(r.policy);
    res.reachable = std::move(r.reachable);
    engine::add_exchanged(r.exchanged, res);
  };
  if (!o.certified) {
    RoundingScope nearest(Dir::Nearest);
    auto r = MinOverActions<Dir::Nearest>(m, o, true, extract).run();
    res.lower = res.upper = o.log2 ? r.value / std::log(2.0) : r.value;
    finish(r);
  } else {
    typename MinOverActions<Dir::Down>::Result lower;
    typename MinOverActions<Dir::Up>::Result upper;
    engine::run_two_passes(
        o.threads, [&](bool report) { lower = MinOverActions<Dir::Down>(m, o, report, false).run(); },
        [&](bool report) { upper = MinOverActions<Dir::Up>(m, o, report, extract).run(); });
    engine::check_passes_ordered(lower.value, upper.value);
    engine::entropy_enclosure(lower.value, upper.value, o.log2, res);
    finish(upper);
    engine::add_exchanged(lower.exchanged, res);
  }
  res.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return res;
}
}  // namespace

BoundsResult bounds_optimum(const Model& m, const BoundsOptions& o) {
  return engine::resumable(o, [&] { return optimum(m, o); });
}

}  // namespace apx

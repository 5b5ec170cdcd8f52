// bounds_optimum: min over all observation-based policies of H(S0 | Y_{0:T}), by the belief
// induction (induction.hpp) with the minimum over actions, and the optimal policy it chose (as
// a memory K = T policy when that fits, else as the rows of its table).
#include <algorithm>
#include <cmath>
#include <tuple>

#include "apx/engine/bounds.hpp"
#include "apx/engine/optimum.hpp"
#include "../bounds/passes.hpp"

namespace apx {

namespace {
using engine::BeliefInduction;
using engine::BeliefLevel;

template <Dir D>
class MinOverActions : public BeliefInduction<D, MinOverActions<D>> {
  using Base = BeliefInduction<D, MinOverActions<D>>;
  friend Base;
  friend engine::LevelStore;  // the checkpoint hooks
  using Base::levels_;
  using Base::nA_;
  using Base::nO_;
  using Base::o_;

 public:
  static constexpr bool carries_masses = false;
  struct Result : engine::PassResult {
    Policy policy;
    std::vector<char> reachable;
    std::vector<std::pair<std::vector<int>, int>> table_rows;  // walk: (history, action)
  };

  // extract: keep every level and return the choices as a K = T policy; else, when reporting,
  // walk them into table rows.
  MinOverActions(const Model& m, const BoundsOptions& o, bool report, bool extract)
      : Base(m, o, report, "backward induction"), extract_(extract), count_last_(report && o.horizon > 0),
        walk_(report && !extract && o.extract_policy) {}

  Result run() {
    Result res;
    static_cast<engine::PassResult&>(res) = this->induce();
    // the last step's distinct beliefs, by their merge keys' hashes
    if (count_last_) res.nodes_per_step.push_back(this->distinct_over_ranks(last_keys_));
    if (extract_) extract_policy(res);
    if (walk_) walk_table(res);
    return res;
  }

 private:
  bool extract_, count_last_, walk_;
  int root_choice_ = 0;
  std::vector<std::uint64_t> last_keys_;    // the last step's merge keys (a count only)
  std::vector<std::uint8_t> leaf_choices_;  // walk: per node of step T-1 (in order) and o, the last action (255: none)
  static constexpr std::size_t kMaxRows = 1000000;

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

  // the leaves: the root's choice (horizon 0), the last step's keys and choices
  void root_leaf(int choice) { root_choice_ = choice; }
  void leaf_done(std::uint32_t, int, std::uint32_t q2, double c, double) {
    if (count_last_) last_keys_.push_back(this->key_hash(c, q2));
  }
  void node_value(std::uint32_t, int ch, double, const std::vector<int>& last_choice) {
    if (walk_)
      for (int ob = 0; ob < nO_; ++ob)
        leaf_choices_.push_back(static_cast<std::uint8_t>(last_choice[ch * nO_ + ob] < 0 ? 255 : last_choice[ch * nO_ + ob]));
  }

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

  // The chosen actions from the root, level by level: node(t, n, payload, a) at each node the
  // walk reaches (a: its choice), and along the chosen action's edges the children with
  // child(payload, o) as theirs. In one process or over ranks alike (the exchange routes each
  // item to the rank holding its node); stops once stop() (every rank alike).
  template <class Node, class Child, class Stop>
  void walk(std::vector<int> root, Node&& node, Child&& child, Stop&& stop) {
    const int T = o_.horizon;
    engine::RouteItems next;
    if (!this->spread() || this->me_ == 0) next.emplace_back(0, std::move(root));
    for (int t = 0; t < T; ++t) {
      const engine::RoutedItems here = this->route(t, next);
      next.clear();
      const BeliefLevel& L = levels_[t];
      for (const auto& [n, payload] : here) {
        const int a = L.choice[n];
        node(t, n, payload, a);
        if (t == T - 1) continue;
        for (std::uint64_t e = L.edge_start[n]; e < L.edge_start[n + 1]; ++e)
          if (L.edge_ao[e] / nO_ == a) next.emplace_back(L.edge_child[e], child(payload, L.edge_ao[e] % nO_));
      }
      if (stop()) return;
    }
  }

  // The optimal policy's rows, history -> action, for the histories that occur under it: the walk
  // follows the chosen action's edges, and the last step's choices were kept per (node, o). Over
  // ranks, each rank's rows are gathered on rank 0 and sorted there (the same set as one
  // process's; the other ranks keep none). None once the rows pass kMaxRows.
  void walk_table(Result& res) {
    const int T = o_.horizon;
    if (T == 0) {
      res.table_rows = {{{}, root_choice_}};
      return;
    }
    std::vector<std::pair<std::vector<int>, int>> rows;
    std::uint64_t total = 0;
    std::size_t counted = 0;
    bool over = false;
    walk(
        {},
        [&](int t, std::size_t n, const std::vector<int>& h, int a) {
          rows.emplace_back(h, a);
          if (t < T - 1) return;
          for (int ob = 0; ob < nO_; ++ob) {
            const std::uint8_t last = leaf_choices_[n * static_cast<std::size_t>(nO_) + ob];
            if (last == 255) continue;
            auto h2 = h;
            h2.push_back(ob);
            rows.emplace_back(std::move(h2), last);
          }
        },
        [](const std::vector<int>& h, int ob) {
          auto h2 = h;
          h2.push_back(ob);
          return h2;
        },
        [&] {
          total += this->spread() ? ranks::sum(this->channel(), rows.size() - counted) : rows.size() - counted;
          counted = rows.size();
          return over = total > kMaxRows;
        });
    if (over) return;
    if (this->spread()) {
      ByteWriter mine;
      for (const auto& [h, a] : rows) {
        mine.field(static_cast<std::uint32_t>(h.size()));
        for (int v : h) mine.field(static_cast<std::int32_t>(v));
        mine.field(static_cast<std::int32_t>(a));
      }
      rows.clear();
      for (const ranks::Bytes& b : ranks::gather(this->channel(), mine.bytes()))
        for (ByteReader p(b, "bounds mode over ranks: the table's rows"); !p.done();) {
          std::vector<int> h(p.take<std::uint32_t>());
          for (int& v : h) v = p.take<std::int32_t>();
          const int a = p.take<std::int32_t>();
          rows.emplace_back(std::move(h), a);
        }
    }
    std::sort(rows.begin(), rows.end());
    res.table_rows = std::move(rows);
  }

  // The upper pass's choices as a K = T policy (each merged node's choice serves all its
  // histories, and by monotonicity its value stays below the node's upper bound): the last
  // step's actions from its leaves, made again. Over ranks, each rank's (memory state, action)
  // choices are gathered on rank 0, which alone holds the policy.
  void extract_policy(Result& res) {
    const int T = o_.horizon;
    OptimalPolicyBuilder p(this->m_, T);
    if (!p.fits()) return;  // alike on every rank
    if (T == 0) {
      p.choose(0, root_choice_);
      p.finish(res.policy, res.reachable);
      return;
    }
    std::vector<std::pair<int, int>> chosen;  // (q, a)
    walk(
        {0},
        [&](int t, std::size_t n, const std::vector<int>& item, int a) {
          const int q = item[0];
          chosen.emplace_back(q, a);
          if (t < T - 1) return;
          const BeliefLevel& L = levels_[t];
          for (int ob = 0; ob < nO_; ++ob) {
            if (this->child(L, n, a * nO_ + ob) > 0) {
              int a_last = 0;
              this->leaf(0, &a_last);
              chosen.emplace_back(p.next(q, ob), a_last);
            }
            this->clear_f();
          }
        },
        [&](const std::vector<int>& item, int ob) { return std::vector<int>{p.next(item[0], ob)}; }, [] { return false; });
    if (this->spread()) {
      ByteWriter mine;
      for (const auto& [q, a] : chosen) mine.field(static_cast<std::int32_t>(q)), mine.field(static_cast<std::int32_t>(a));
      const std::vector<ranks::Bytes> all = ranks::gather(this->channel(), mine.bytes());
      if (this->me_ != 0) return;
      chosen.clear();
      for (const ranks::Bytes& b : all)
        for (ByteReader c(b, "bounds mode over ranks: the policy's choices"); !c.done();) {
          const int q = c.take<std::int32_t>();
          chosen.emplace_back(q, c.take<std::int32_t>());
        }
    }
    for (const auto& [q, a] : chosen) p.choose(q, a);
    p.finish(res.policy, res.reachable);
  }
};

}  // namespace

BoundsResult bounds_optimum(const Model& m, const BoundsOptions& o) {
  // keep every level for the policy table only when the table fits (memory K = T)
  double histories = 0, power = 1;
  for (int t = 0; t <= o.horizon && histories <= o.max_policy_histories; ++t, power *= m.n_obs()) histories += power;
  const bool extract = o.extract_policy && histories <= o.max_policy_histories;
  auto take = [](auto& r, BoundsResult& res) {
    res.table_rows = std::move(r.table_rows);
    res.policy = std::move(r.policy);
    res.reachable = std::move(r.reachable);
  };
  return engine::run_passes(
      m, o,
      [&](auto dir, bool report) {
        constexpr Dir D = decltype(dir)::value;
        return MinOverActions<D>(m, o, report, D == Dir::Down ? false : extract).run();  // the upper pass's policy
      },
      take, [&](auto&, auto& upper, BoundsResult& res) { take(upper, res); });
}

}  // namespace apx

// Tree mode: depth first over every history, streaming, memory O(T x model). Each leaf adds
// its term through the leaf term's leaf_contribution (leaf_term.hpp).
// Internal to src/engine/; instantiated per arithmetic in run_*.cpp.
#pragma once
#include "enumeration.hpp"

namespace apx::engine {

template <class A>
class TreeRun {
 public:
  using P = typename A::P;
  using R = typename A::R;
  using F = P;  // forward vectors are carried in the weights' type
  using JetP = Jet<P>;
  explicit TreeRun(const RunContext<A>& c) : c_(c) {}

  StrategyOutcome run(Accumulator<A>& acc) {
    run_tree(acc);
    StrategyOutcome how;
    how.mode = "tree";
    how.classes = work_done_.load();
    return how;
  }

 private:
  const RunContext<A>& c_;
  std::atomic<std::uint64_t> work_done_{0};

  struct Node {
    int depth, q;
    std::vector<F> alpha;
    JetP u;
  };

  void dfs(int depth, int q, const std::vector<F>& alpha, const JetP& u, Accumulator<A>& acc) {
    if ((++work_done_ & 1023u) == 0) {
      c_.check_interrupt();
      c_.guard_time("tree mode");
    }
    // Per-depth scratch (jets and vectors are assigned, reusing their limbs, not reallocated).
    thread_local std::vector<JetP> weights;
    thread_local std::vector<std::vector<F>> children;
    // Sized once for the whole horizon: a resize in a nested call would move what callers hold.
    if (weights.size() < static_cast<std::size_t>(c_.o.horizon) + 1) {
      weights.resize(c_.o.horizon + 1);
      children.resize(c_.o.horizon + 1);
    }
    std::vector<F>& child = children[depth];
    for (int a = 0; a < c_.nA; ++a) {
      if (!c_.carrier.allowed[q][a]) continue;
      JetP& ua = weights[depth];
      ua = u;
      c_.carrier.mul_factor(ua, q, a);
      if (depth == c_.o.horizon) {
        R shared(0);  // the observations after action a share the weight jet ua
        for (int o = 0; o < c_.nO; ++o)
          if (c_.ops.leaf_vector(alpha, a, o, child)) c_.leaf.leaf_contribution(ua, child, 1, acc, &shared);
        c_.leaf.add_log_terms(ua, shared, acc);
        continue;
      }
      for (int o = 0; o < c_.nO; ++o)
        if (c_.ops.step(alpha, a, o, child)) dfs(depth + 1, c_.p.next[q][o], child, ua, acc);
    }
  }

  void run_tree(Accumulator<A>& acc) {
    const std::vector<Node> tasks =
        c_.prefix_tasks(Node{0, 0, c_.ops.initial, c_.carrier.unit()}, [&](const Node& n, int a, int o, const std::vector<F>& alpha) {
          JetP ua = n.u;
          c_.carrier.mul_factor(ua, n.q, a);
          return Node{n.depth + 1, c_.p.next[n.q][o], alpha, std::move(ua)};
        });
    auto fresh = [&] {
      auto part = std::make_unique<Accumulator<A>>();
      part->init(c_.dim, c_.grad, c_.hess);
      return part;
    };
    c_.template run_tasks_in_order<Accumulator<A>>(
        tasks.size(), fresh, [&](std::size_t i, Accumulator<A>& part) { dfs(tasks[i].depth, tasks[i].q, tasks[i].alpha, tasks[i].u, part); },
        [&](Accumulator<A>& part) {
          acc.add(part);
          part.zero();
        });
  }
};

}  // namespace apx::engine

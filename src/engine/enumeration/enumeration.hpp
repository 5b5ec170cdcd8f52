// The enumeration's run context: what every strategy (tree.hpp, score_tree.hpp, merged.hpp)
// shares: the model's operators (operators.hpp) in the run's arithmetic, the leaf term that
// computes H(S0 | Y) (leaf_term.hpp), the derivative carrier the run chose with the policy's
// factors (carrier.hpp), the guards and progress, and the tasks on the one task runner
// (runtime/tasks.hpp). The result is assembled apart (result.hpp).
// Internal to src/engine/; included by the explicit instantiation files run_*.cpp only.
#pragma once
#include <chrono>
#include <cstddef>
#include <string>
#include <utility>
#include <vector>

#include "apx/common/error.hpp"
#include "apx/engine/engine.hpp"
#include "apx/numbers/arith.hpp"
#include "apx/runtime/projection.hpp"
#include "apx/runtime/tasks.hpp"
#include "carrier.hpp"
#include "enumeration_count.hpp"
#include "jets.hpp"
#include "leaf_term.hpp"
#include "operators.hpp"
#include "result.hpp"

namespace apx::engine {

template <class A>
class RunContext {
 public:
  using P = typename A::P;
  using R = typename A::R;
  using F = P;  // forward vectors are carried in the weights' type
  using FT = NumberTraits<F>;
  using JetP = Jet<P>;

  // tree_nodes: the exact node count of a tree run (from estimate_work), for the time guard.
  RunContext(const Model& model, const Policy& policy, const EngineOptions& options, double tree_node_count)
      : m(model),
        p(policy),
        o(options),
        N(model.n_states()),
        nA(model.n_actions()),
        nO(model.n_obs()),
        S(static_cast<int>(model.initial_support.size())),
        dim(policy.n_params()),
        bits(options.precision_bits),
        grad(options.gradient || options.hessian),
        hess(options.hessian),
        ops(model),
        leaf(S, dim, bits, grad, hess),
        carrier(policy, options, nA, leaf),
        tree_nodes(tree_node_count) {}

  const Model& m;
  const Policy& p;
  const EngineOptions& o;
  int N, nA, nO, S, dim;
  int bits;         // MPFI precision of the logarithms (exact) and of MPFI intervals
  bool grad, hess;  // the weights carry gradient / Hessian jets (or, with score, count masses)
  Operators<F> ops;
  LeafTerm<A> leaf;
  DerivativeCarrier<A> carrier;
  double tree_nodes;  // tree mode's exact node count, for its time guard
  std::chrono::steady_clock::time_point start = std::chrono::steady_clock::now();

  EngineResult result(const Accumulator<A>& acc, const StrategyOutcome& how) const {
    return assemble_result(acc, how, o, S, dim, bits);
  }

  double elapsed() const { return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(); }

  // The user's wall-clock limit, enforced while running (0: none); nothing is projected from it.
  void guard_time(const char* what) const {
    if (o.max_seconds > 0 && elapsed() > o.max_seconds)
      throw TimeLimitReached(time_limit_message(what, o.horizon, elapsed(), o.max_seconds));
  }

  void check_interrupt() const {
    if (interrupt_requested()) throw Interrupted();
  }

  void report(double fraction, const std::string& stage) const {
    if (o.progress) o.progress(fraction, stage);
  }

  // Tree mode's fixed task list: prefixes expanded breadth first until there are at least 8
  // (independent of the thread count, so that every thread count adds the same partial sums in
  // the same order). make(task, a, o, alpha) is the child of `task` by action a and observation
  // o, whose forward vector is alpha; Task has depth, q and alpha.
  template <class Task, class Make>
  std::vector<Task> prefix_tasks(Task root, Make make) const {
    std::vector<Task> tasks;
    tasks.push_back(std::move(root));
    while (tasks.size() < 8 && tasks.front().depth < o.horizon) {
      std::vector<Task> next;
      std::vector<F> child;
      for (const Task& n : tasks)
        for (int a = 0; a < nA; ++a) {
          if (!carrier.allowed[n.q][a]) continue;
          for (int ob = 0; ob < nO; ++ob)
            if (ops.step(n.alpha, a, ob, child)) next.push_back(make(n, a, ob, child));
        }
      tasks.swap(next);
      if (tasks.empty()) break;
    }
    return tasks;
  }

  // fn(i) for every task i in [0, n) on the run's threads (runtime/tasks.hpp), each worker
  // under the arithmetic's per-thread state (its rounding).
  template <class Fn>
  void parallel_for(std::size_t n, Fn&& fn) const {
    run_tasks<typename A::ThreadScope>(o.threads, n, std::forward<Fn>(fn));
  }

  // Tree mode's tasks: work(i, buffer), folded in task order (the same sums for every thread
  // count), with progress as they are folded.
  template <class Buffer, class Make, class Work, class Fold>
  void run_tasks_in_order(std::size_t n, Make&& make, Work&& work, Fold&& fold) const {
    std::size_t folded = 0;
    const auto t0 = std::chrono::steady_clock::now();
    apx::run_tasks_in_order<Buffer, typename A::ThreadScope>(o.threads, n, std::forward<Make>(make), std::forward<Work>(work),
                                                             [&](Buffer& b) {
                                                               fold(b);
                                                               ++folded;
                                                               if (o.progress && std::chrono::steady_clock::now() - t0 >
                                                                                     std::chrono::milliseconds(200))
                                                                 report(static_cast<double>(folded) / n, "tree");
                                                             });
  }
};

}  // namespace apx::engine

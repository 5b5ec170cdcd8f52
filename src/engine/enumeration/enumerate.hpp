// One enumeration run: the shared context, the strategy the options name, the result.
// Internal to src/engine/; instantiated per arithmetic in run_*.cpp.
#pragma once
#include <chrono>

#include "apx/numbers/arith.hpp"
#include "merged.hpp"
#include "score_tree.hpp"
#include "strategies.hpp"
#include "tree.hpp"

namespace apx::engine {

template <class A>
EngineResult enumerate(const Model& m, const Policy& p, const EngineOptions& o, double tree_nodes) {
  const RunContext<A> c(m, p, o, tree_nodes);
  const auto t0 = std::chrono::steady_clock::now();
  Accumulator<A> acc;
  acc.init(c.dim, c.grad, c.hess);
  const StrategyOutcome how = o.mode == Mode::Merged                ? MergedRun<A>(c).run(acc)
                              : o.derivatives == Derivatives::Score ? ScoreTreeRun<A>(c).run(acc)
                                                                    : TreeRun<A>(c).run(acc);
  EngineResult res = c.result(acc, how);
  res.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return res;
}

}  // namespace apx::engine

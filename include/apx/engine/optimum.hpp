// The best observation-based policy of all (Definition 2 of the paper), by backward induction
// over beliefs. For a fixed sequence y the posterior P(s0 | y) does not depend on the policy, so
// H(S0 | Y_{0:T}) is multilinear in the action distributions of the observation histories and
// its minimum is attained by a deterministic policy:
//   b_t = P(s0, s_t | o_{0:t-1}, a_{0:t-1})            (a belief over pairs)
//   V_T(b) = min_a sum_o P(o | b, a) H(S0 | b, a, o)    (the entropy after the last emission)
//   V_t(b) = min_a sum_o P(o | b, a) V_{t+1}(b')
// Histories that reach the same belief share their value; beliefs are merged exactly (rational
// vectors) or, in the interval and double modes, on a 2^-40 grid (see optimize_directed).
#pragma once
#include <functional>
#include <cstdint>
#include <nlohmann/json_fwd.hpp>
#include <vector>

#include "apx/numbers/enclosure.hpp"
#include "apx/runtime/run_control.hpp"
#include "apx/model/model.hpp"
#include "apx/model/policy.hpp"
#include "apx/runtime/projection.hpp"

namespace apx {

struct OptimumOptions {
  int horizon = 0;
  Arithmetic arithmetic = Arithmetic::Exact;  // Exact (rational beliefs, MPFI logarithms), Interval or Double
  bool log2 = true;
  int precision_bits = 128;  // exact: the MPFI precision of the logarithms
  double max_beliefs = 5e6;  // refuse once the beliefs held would exceed this
  double max_seconds = 0;    // a wall-clock limit, enforced while running (TimeLimitReached); 0: none
  int threads = 2;           // interval: the lower and upper inductions run side by side
  ProgressFn progress;
  LevelCheckpoint checkpoint;  // interval, double: per-level checkpoints (run_control.hpp); ignored by the exact induction
};

struct OptimumResult {
  std::string arithmetic;                    // "exact", "interval" or "double"
  Enclosure optimum;                         // min over all observation-based policies of H(S0 | Y_{0:T})
  std::vector<std::uint64_t> beliefs_per_step;  // distinct reachable beliefs b_0 .. b_T (interval, double: b_T by hash)
  std::uint64_t leaves = 0;  // interval, double: beliefs b_T evaluated, one per (node of step T-1, a, o), not merged
  double work = 0;           // exact: bytes of the rational beliefs built (their sizes grow); a count for plans
  double seconds = 0;
  // An optimal deterministic policy: memory K = T (the whole observation history), 0/1
  // probabilities; histories that cannot occur under it get the first action.
  Policy policy;
  std::vector<char> reachable;  // [memory state]: the history occurs under the policy
  // interval and double mode, when `policy` does not fit: the table's rows (history, action)
  std::vector<std::pair<std::vector<int>, int>> table_rows;
  std::vector<std::uint64_t> exchanged_per_step;  // interval, double over MPI ranks: BoundsResult's
  // exact mode: at some belief a rival action's value enclosure meets the chosen one's (equal
  // values included): the choice could not be separated from it; interval, double: false
  bool ties = false;
  // Interval and double past the horizon that fits (and at kInfiniteHorizon): the optimum is
  // bounded from this horizon instead (docs/horizon.md, Theorem 6): below by the genie's
  // induction, above by the optimum there, which `policy` attains at every longer horizon; -1:
  // computed at the horizon asked.
  int bounded_from = -1;
  std::vector<std::string> notes;  // what the run decided on its own (option references)
};

OptimumResult optimize(const Model& m, const OptimumOptions& o);

// An optimal policy as every induction hands it over (the exact one, bounds mode's over one
// process or over ranks): memory K = T, the memory state being the observation history, with
// 0/1 probabilities. choose(q, a) for each history the policy reaches; the others get the
// first action. fits() is false when the histories are too many to write (empty_policy
// refuses): the optimum then stands without its policy.
class OptimalPolicyBuilder {
 public:
  OptimalPolicyBuilder(const Model& m, int horizon);
  bool fits() const { return fits_; }
  int next(int q, int o) const { return policy_.next[q][o]; }
  void choose(int q, int a);
  // the policy and which memory states it reaches, moved out
  void finish(Policy& policy, std::vector<char>& reachable);

 private:
  bool fits_ = false;
  Policy policy_;
  std::vector<char> set_;
};

// The exact induction at o.horizon, projected from exact runs at horizons 0, 1, ... until one
// builds kOptimumProbeWork bytes of beliefs (OptimumResult::work: counts, so the same on every
// machine), by their growth (projection.hpp: CountProbe).
CountProbe probe_exact_optimum(const Model& m, const OptimumOptions& o);
constexpr double kOptimumProbeWork = 2e6;   // bytes of beliefs: the probe's last horizon builds this
constexpr double kOptimumExactWork = 1e8;   // bytes: auto arithmetic takes exact up to this projection
constexpr double kOptimumNoteWork = 1e8;    // bytes: past this, exact asked for gets a note

// apx optimize's choice of arithmetic (and Python's apx.optimize): with auto_arithmetic, exact
// beliefs when the probe projects them within kOptimumExactWork, else the interval induction (a
// note says so); exact asked for and projected past kOptimumNoteWork gets a note and runs under
// the live guards (max_beliefs, max_seconds): a projection never refuses. Notes use error.hpp's
// option references.
struct OptimumRequest {
  bool auto_arithmetic = true;  // otherwise o.arithmetic is the caller's
  std::function<void(const std::string&)> on_note;
};
OptimumResult optimize_auto(const Model& m, OptimumOptions o, const OptimumRequest& request);

// The interval and double modes: bounds_optimum (bounds.hpp), two inductions rounded down and
// up in doubles (one to nearest for double).
OptimumResult optimize_directed(const Model& m, const OptimumOptions& o);

// The best deterministic policy with memory K (the last K observations), by exhaustive search:
// every assignment of an action to each memory state, each evaluated by the exact engine
// (exact arithmetic, tree mode, H only). Refused above max_policies assignments.
struct MemoryOptimum {
  int memory = 0;
  std::uint64_t policies = 0;  // assignments evaluated
  Enclosure best;              // the smallest H among them (certified)
  Policy policy;               // one that attains it
};
MemoryOptimum best_deterministic_memory_policy(const Model& m, int memory, int horizon, double max_policies = 2e4);

// The optimal policy as a history-to-action table: {"format": "apx-optimal-policy/1", "horizon",
// "rows": [{"history": [...observations], "action": name}]} for the reachable histories.
nlohmann::json optimal_policy_table(const OptimumResult& r, const Model& m);

}  // namespace apx

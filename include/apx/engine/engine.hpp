// The enumeration engine: H(S0 | Y_{0:T}), its gradient and Hessian in the softmax logits,
// and the sequence count, computed by enumerating every observation sequence.
//
// The mathematics, for a policy pi_theta and horizon T (y = (o_{0:T}, a_{0:T})):
//   P(s0, y) = mu0(s0) * prod_t pi(a_t | q_t) * 1^T A_{o_T|a_T} ... A_{o_0|a_0} 1_{s0}
//   H        = - sum_{y, s0: P(s0,y) > 0} P(s0, y) log( P(s0, y) / P(y) )
// Derivatives (Derivatives, below): by default through the score identity (P(s0 | y) does not
// depend on the logits, so only visit counts of the policy's factors travel); with Jets they
// differentiate this definition directly: every P(s0, y) is carried as a jet (value, gradient,
// Hessian) built by the product rule, and the quotient and the logarithm are differentiated as
// jets. No identity of the paper is used by Jets: apx verify checks the claims against them.
//
// Where H is computed: evaluate() (src/engine/plan/evaluate.cpp) -> src/engine/enumeration/enumeration.hpp,
// RunContext::leaf_contribution.
#pragma once
#include <atomic>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "apx/engine/bounds.hpp"
#include "apx/numbers/enclosure.hpp"
#include "apx/model/model.hpp"
#include "apx/model/policy.hpp"
#include "apx/runtime/run_control.hpp"

namespace apx {

// Auto: merged when a short probe (the first kAutoProbeDepth levels, merged in doubles without
// derivatives) finds at most a fifth as many classes as tree nodes and leaves, or when the tree
// would exceed max_work; tree otherwise, since merging costs more than it saves when little
// merges.
// Bounds: H only, interval or double: bounds_policy_entropy (bounds.hpp), two inductions in
// doubles rounded down and up; far cheaper than merged at scale, no derivatives.
enum class Mode { Auto, Tree, Merged, Bounds };

// How the gradient and Hessian are computed (tree and merged modes; Score is the default):
// Jets: every history's policy weight carries its derivatives (the product rule), and the leaf
//   differentiates P(s0, y), P(y) and log P(s0 | y) as jets; no identity of the paper is used
//   (the independent reference, and what apx verify compares the claims against).
// Score: the score identity. P(s0 | y) does not depend on theta, so with Phi(y) = sum_s0
//   P(s0, y) log P(s0 | y) and N_{q,a}(y) the visits of memory q with action a,
//     dH/dtheta_{q,a} ~ sum_y Phi N_{q,a} - pi(a|q) sum_b sum_y Phi N_{q,b},
//   and the Hessian from sum_y Phi N_i N_j and the softmax's second derivative
//   -N_q pi_a ([a=c] - pi_c); only scalar weights travel, and each edge adds its subtree's Phi.
enum class Derivatives { Jets, Score };
constexpr int kAutoProbeDepth = 4;

struct EngineOptions {
  int horizon = 0;
  Arithmetic arithmetic = Arithmetic::Exact;
  Mode mode = Mode::Auto;
  int threads = 1;
  int precision_bits = 128;  // MPFI precision for logarithms (exact) and for interval above 53
  bool gradient = true;
  bool hessian = false;
  bool log2 = true;          // bits; false: nats
  double max_work = 5e6;     // node expansions allowed (tree) or merged classes allowed
  double max_memory = 0;     // bytes for the merged levels; 0: default_max_memory() (60% of what the process may use)
  double max_seconds = 0;    // a wall-clock limit, enforced while running (TimeLimitReached); 0: none
  // Certified truncation (merged mode, interval or double arithmetic): drop the lightest
  // classes, of total probability at most this, and widen the enclosures by their bound.
  double prune_mass = 0;
  Derivatives derivatives = Derivatives::Score;  // apx verify and its claims ask for Jets
  int merge_bits = 40;       // bounds mode: the merge grid (BoundsOptions::merge_bits)
  // Past the horizon that fits, and at horizon kInfiniteHorizon, bounds mode bounds H from the
  // levels it can build (BoundsOptions::frontier) and stops once upper - lower <= gap (bits or
  // nats, as log2; 0: at the horizon or the budget).
  double gap = 0;
  ProgressFn progress;       // optional
  LevelCheckpoint checkpoint;  // bounds mode: per-level checkpoints (run_control.hpp); ignored by the others
};

struct EngineResult {
  std::string arithmetic;    // "exact", "interval", "double"
  std::string log_base;      // "2" or "e"
  std::string mode;          // "tree", "merged" or "bounds": the mode that ran
  std::string derivatives = "score";  // "jets" or "score" (Derivatives); bounds mode: "score"
  int horizon = 0;
  int precision_bits = 0;
  int working_bits = 0;      // the bits MPFI carries for precision_bits (a little more: mpfi.hpp)
  std::string sequences;     // number of y with P_theta(y) > 0, decimal
  std::uint64_t classes = 0; // forward states expanded (tree: nodes; merged: distinct classes)
  std::uint64_t exact_merge_checks = 0;  // interval merged mode: merges confirmed in exact rationals
  std::uint64_t hull_merges = 0;         // interval merged mode without derivatives: merges by hull
  double pruned_mass = 0;                // upper bound on the probability left out by prune_mass
  double work = 0;  // merged: bytes of the classes of every level built, rational sizes included; a
                    // count that does not depend on the machine (the plan's probes read it)
  Enclosure entropy;
  std::vector<Enclosure> gradient;  // index Policy::param_index(q, a)
  std::vector<Enclosure> hessian;   // row-major D x D, empty unless requested
  std::vector<std::uint64_t> exchanged_per_step;  // bounds mode over MPI ranks: BoundsResult's
  FrontierReport frontier;   // bounds past the horizon that fits: how they were obtained (used: they were)
  std::vector<std::string> notes;  // what the run decided on its own (option references as in error.hpp)
  double seconds = 0;
};

// Work needed by a run, computed exactly from the zero pattern of the model and policy.
struct WorkEstimate {
  std::vector<long double> sequences_per_depth;  // histories o_{0:t-1} of positive probability, t = 0..T+1
  long double tree_nodes = 0;                    // sum of the above: tree-mode expansions
  bool exact = true;                             // false when the count itself was too large to finish
};

WorkEstimate estimate_work(const Model& m, const Policy& p, int horizon, double cap = 5e6);

// Computes H, gradient (and Hessian). Throws InputError (unsupported combination),
// WorkRefused (over max_work) or Interrupted (Ctrl-C via request_interrupt()).
EngineResult evaluate(const Model& m, const Policy& p, const EngineOptions& opts);

// The plan of a tree or merged run, made before it from counts alone, so that the same request
// gets the same plan on every machine under any load. The mode: Mode::Auto's choice (tree or
// merged, by the classes a short merged run finds) or the one asked. A tree is planned from its
// exact node count (estimate_work). A merged run is probed at horizons 0, 1, ... in its own
// arithmetic and derivatives until one builds kPlanProbeWork bytes of classes
// (EngineResult::work), and its classes and work are projected to T by their growth
// (projection.hpp: CountProbe). The plan does not fit when the projection passes max_work
// classes or kPlanWork bytes, or a probe meets a budget: auto mode then runs bounds mode where
// it may. A plan never refuses: a projection can err, so a run that must go on (a posterior
// table, pruning, exact arithmetic asked for) runs under its live guards, which count what was
// built.
constexpr double kPlanProbeWork = 2e7;  // bytes: the probe's last horizon builds at least this
constexpr double kPlanWork = 4e10;      // bytes: merged mode planned up to this projected work
constexpr double kPlanNoteWork = 4e9;   // bytes: past this, a note names bounds mode as far faster
struct ModePlan {
  Mode mode = Mode::Tree;         // Tree or Merged
  bool fits = true;               // within max_work and kPlanWork, as projected
  bool probed = false;            // a merged probe ran (the projections below are its)
  int probe_horizon = -1;         // the probe's last horizon
  double projected_classes = 0;   // at the full horizon
  double projected_work = 0;      // bytes, at the full horizon
  double estimated_seconds = 0;   // at the probe's rate on this machine: printed, never compared
  std::string over;               // when it does not fit: why (options named as in error.hpp)
};
ModePlan plan_mode(const Model& m, const Policy& p, const EngineOptions& opts);
// "merged enumeration at horizon 8 is projected to build 310000 classes, 2.1 GB (from runs up to
// horizon 6; about 40 s on this machine)": the plan's projection, for notes.
std::string plan_projection_text(const ModePlan& plan, int horizon);
// What bounds mode computes for a request, as refusals and notes name it.
inline const char* bounds_mode_computes(bool hessian) { return hessian ? "H, the gradient and the Hessian" : "H and the gradient"; }

// ---- `apx exact`'s auto: the arithmetic, the mode and the precision chosen for the caller ----
// How auto arithmetic chose the MPFI precision (printed with the result).
struct PrecisionChoice {
  bool chosen = false;
  double first_width = 0;  // H's width in the first pass (double intervals, H alone)
  double first_seconds = 0;
  int runs = 0;            // interval runs after the first pass
};
// Interval runs to a target width: without a given precision (given_precision <= 0) and for a
// width doubles cannot reach, a first pass in double intervals measures their width and the
// precision follows from it; a run still wider than `width` is repeated with the bits its width
// asks for (up to 4096). o.precision_bits ends as the precision of the result. A note (option
// references as in error.hpp) is added when double intervals were asked and stay too wide.
EngineResult evaluate_to_width(const Model& m, const Policy& p, EngineOptions& o, double width, int given_precision,
                               PrecisionChoice& choice, std::vector<std::string>* notes = nullptr);

struct AutoRequest {
  bool auto_arithmetic = true;  // choose it; otherwise o.arithmetic is the caller's
  double width = 1e-25;         // the enclosure width auto arithmetic aims at
  int given_precision = 0;      // > 0: the caller fixed the precision (auto starts there)
  bool posterior = false;       // a posterior table goes with the run: tree or merged only
  std::function<void(const std::string&)> on_note;  // each note as it is made (before the run)
};
struct AutoRun {
  EngineResult result;
  PrecisionChoice choice;
  std::vector<std::string> notes;  // what was decided, one line each (option references)
  bool planned = false;            // auto mode made a plan (below)
  ModePlan plan;
};
// The request as `apx exact` runs it. Auto arithmetic: exact for rational probabilities (and no
// pruning), else double intervals when the width allows them, else MPFI at rising precision
// (evaluate_to_width). Tree and merged runs are planned first (plan_mode): past the budget, auto
// mode runs bounds mode when nothing needs the others (a posterior table, pruning, exact asked),
// and otherwise the plan is refused (WorkRefused) naming what fits.
AutoRun evaluate_auto(const Model& m, const Policy& p, EngineOptions o, const AutoRequest& request);

// P(o_{0:t} | a_{0:t}) (Proposition 2's quantity) or, with s0 >= 0, P(o_{0:t} | a_{0:t}, s0), exactly.
Rational sequence_probability(const Model& m, const std::vector<int>& actions, const std::vector<int>& observations,
                              int s0 = -1);

// The posterior table: every y with P(y) > 0, its probability and P(s0 | y), exactly.
struct PosteriorRow {
  std::vector<int> actions, observations;
  Rational probability;
  std::vector<Rational> posterior;  // over Model::initial_support
};
std::vector<PosteriorRow> posterior_table(const Model& m, const Policy& p, int horizon, std::size_t limit);

}  // namespace apx

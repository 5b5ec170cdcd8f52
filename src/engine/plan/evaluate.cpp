// evaluate(): the checks of a request, the plan of a tree or merged run (auto mode's choice
// and its projection), bounds mode's translation, and the dispatch to the arithmetic.
#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "apx/engine/bounds.hpp"
#include "apx/engine/engine.hpp"
#include "apx/common/error.hpp"
#include "apx/runtime/projection.hpp"
#include "../enumeration/enumeration_count.hpp"
#include "../enumeration/strategies.hpp"

namespace apx {

namespace {
Mode choose_mode(const Model& m, const Policy& p, const EngineOptions& opts, const WorkEstimate& w) {
  if (!w.exact || static_cast<double>(w.tree_nodes) > opts.max_work) return Mode::Merged;
  EngineOptions probe;
  probe.horizon = std::min(opts.horizon, kAutoProbeDepth);
  probe.arithmetic = Arithmetic::Double;
  probe.mode = Mode::Merged;
  probe.gradient = false;
  probe.threads = 1;
  WorkEstimate pw = estimate_work(m, p, probe.horizon);
  EngineResult r = engine::enumerate_double(m, p, probe, 0);
  // a merged class costs about three tree nodes (denser jets, merging): merge when it saves 5x
  return static_cast<double>(r.classes) * 5 <= static_cast<double>(pw.tree_nodes + pw.sequences_per_depth.back())
             ? Mode::Merged
             : Mode::Tree;
}

// The mode a plan runs: the one asked, merged for pruning, else choose_mode's.
Mode planned_mode(const Model& m, const Policy& p, const EngineOptions& opts, const WorkEstimate& w) {
  return opts.mode == Mode::Tree || opts.mode == Mode::Merged ? opts.mode
         : opts.prune_mass > 0                                ? Mode::Merged
                                                              : choose_mode(m, p, opts, w);
}
}  // namespace

namespace {
// plan_mode with the work estimate of the full horizon already made (evaluate() has it).
ModePlan plan_with(const Model& m, const Policy& p, const EngineOptions& opts, const WorkEstimate& w) {
  ModePlan plan;
  const int T = opts.horizon;
  plan.mode = planned_mode(m, p, opts, w);
  if (plan.mode == Mode::Tree) {  // its exact node count: within max_work or refused by evaluate()
    plan.fits = w.exact && static_cast<double>(w.tree_nodes) <= opts.max_work;
    plan.projected_classes = w.exact ? static_cast<double>(w.tree_nodes) : HUGE_VAL;
    if (!plan.fits) plan.over = "tree mode at horizon " + std::to_string(T) + " needs more than {max_work} node expansions";
    return plan;
  }
  if (T <= 0) return plan;
  EngineOptions c = opts;
  c.mode = Mode::Merged;
  c.progress = {};
  c.max_seconds = 0;  // counts decide; the probe's horizons are bounded by their work
  c.checkpoint = {};
  int tried = 0;
  CountProbe probe;
  try {
    probe = probe_counts(T, kPlanProbeWork, [&](int h) {
      c.horizon = tried = h;
      const EngineResult r = evaluate(m, p, c);
      return RunCounts{r.work, static_cast<double>(r.classes), r.seconds};
    });
  } catch (const TimeLimitReached&) {
    throw;
  } catch (const WorkRefused& e) {
    plan.fits = false;
    plan.over = e.raw() + " (a probe at horizon " + std::to_string(tried) + ")";
    return plan;
  }
  plan.probed = true;
  plan.probe_horizon = probe.horizon();
  plan.projected_classes = probe.projected_size(T);
  plan.projected_work = probe.projected_work(T);
  plan.estimated_seconds = probe.estimated_seconds(T);
  if (plan.projected_classes > opts.max_work) {
    plan.fits = false;
    std::ostringstream msg;
    msg << plan_projection_text(plan, T) << ", over {max_work} " << opts.max_work;
    plan.over = msg.str();
  } else if (plan.projected_work > kPlanWork) {
    plan.fits = false;
    std::ostringstream msg;
    msg << plan_projection_text(plan, T) << ", over auto mode's " << kPlanWork / 1e9 << " GB";
    plan.over = msg.str();
  }
  return plan;
}
}  // namespace

ModePlan plan_mode(const Model& m, const Policy& p, const EngineOptions& opts) {
  return plan_with(m, p, opts, estimate_work(m, p, std::max(0, opts.horizon)));
}

std::string plan_projection_text(const ModePlan& plan, int horizon) {
  std::ostringstream msg;
  msg.precision(2);
  msg << "merged enumeration at horizon " << horizon << " is projected to build ";
  if (plan.projected_classes < 1e15)
    msg << static_cast<long long>(plan.projected_classes) << " classes, ";
  else
    msg << "more than 1e15 classes, ";
  msg << plan.projected_work / 1e9 << " GB (from runs up to horizon " << plan.probe_horizon << "; "
      << estimate_text(plan.estimated_seconds) << ")";
  return msg.str();
}

namespace {
// Mode::Bounds: H, the gradient and the Hessian by the directed-rounding inductions of bounds.hpp.
EngineResult evaluate_bounds(const Model& m, const Policy& p, const EngineOptions& opts) {
  if (opts.arithmetic == Arithmetic::Exact)
    throw InputError("", "{mode}", "bounds mode rounds doubles, so it is not exact", "use {arithmetic interval} (certified) or double");
  if (opts.prune_mass > 0) throw InputError("", "{prune_mass}", "bounds mode does not prune", "drop {prune_mass}");
  BoundsOptions b;
  b.horizon = opts.horizon;
  b.certified = opts.arithmetic == Arithmetic::Interval;
  b.log2 = opts.log2;
  b.threads = opts.threads;
  b.max_beliefs = opts.max_work;
  b.max_beliefs_name = "max_work";
  b.max_seconds = opts.max_seconds;
  b.merge_bits = opts.merge_bits;
  b.progress = opts.progress;
  b.gradient = opts.gradient;
  b.hessian = opts.hessian;
  b.max_memory = opts.max_memory;
  b.checkpoint = opts.checkpoint;
  b.gap = opts.gap;
  EngineResult res;
  BoundsResult r;
  bool frontier = opts.horizon == kInfiniteHorizon;
  if (!frontier) {
    try {
      r = bounds_policy_entropy(m, p, b);
    } catch (const BeliefsOverBudget& refused) {
      // past what fits, the best certified bounds in reach rather than a refusal
      res.notes.push_back(refused.raw() + "; bounding H from the levels that fit instead (docs/horizon.md)" +
                          (b.gradient ? ", without the gradient" : ""));
      frontier = true;
    }
  }
  if (frontier) {
    b.frontier = true;
    b.gradient = b.hessian = false;
    b.checkpoint = LevelCheckpoint();
    b.future_class = future_classes(m);
    r = bounds_policy_entropy(m, p, b);
  }
  res.arithmetic = arithmetic_name(opts.arithmetic);
  res.log_base = opts.log2 ? "2" : "e";
  res.mode = "bounds";
  res.derivatives = "score";  // bounds mode's derivatives are the score identity's
  res.horizon = opts.horizon;
  res.precision_bits = res.working_bits = 53;
  res.frontier = r.frontier;
  WorkEstimate w = frontier ? WorkEstimate{{}, 0, false} : estimate_work(m, p, opts.horizon);
  if (w.exact) res.sequences = engine::count_str(static_cast<engine::Count>(w.sequences_per_depth.back()));
  for (auto c : r.nodes_per_step) res.classes += c;
  res.exchanged_per_step = r.exchanged_per_step;
  res.entropy = b.certified ? enclosure_of_bounds(r.lower, r.upper) : enclosure_of(r.lower);
  for (std::size_t i = 0; i < r.gradient_lower.size(); ++i)
    res.gradient.push_back(b.certified ? enclosure_of_bounds(r.gradient_lower[i], r.gradient_upper[i])
                                       : enclosure_of(r.gradient_lower[i]));
  for (std::size_t i = 0; i < r.hessian_lower.size(); ++i)
    res.hessian.push_back(b.certified ? enclosure_of_bounds(r.hessian_lower[i], r.hessian_upper[i])
                                      : enclosure_of(r.hessian_lower[i]));
  res.seconds = r.seconds;
  return res;
}
}  // namespace

namespace {
// The horizon and the gap target: T >= 0 up to kMaxHorizon, or infinite in bounds mode.
void check_horizon(const EngineOptions& opts) {
  if (opts.horizon < 0) throw InputError("", "{horizon}", "horizon must be >= 0");
  if (opts.horizon == kInfiniteHorizon && opts.mode != Mode::Bounds)
    throw InputError("", "{horizon}", "the infinite horizon is bounded by bounds mode alone", "use {mode bounds} (or auto)");
  if (!(opts.gap >= 0) || !std::isfinite(opts.gap)) throw InputError("", "{gap}", "must be a finite number >= 0");
  if (opts.horizon > kMaxHorizon && opts.horizon != kInfiniteHorizon)
    throw WorkRefused("horizon " + std::to_string(opts.horizon) + " is over the limit of " + std::to_string(kMaxHorizon));
}
}  // namespace

EngineResult evaluate(const Model& m, const Policy& p, const EngineOptions& opts) {
  check_horizon(opts);
  if (!(opts.max_work > 0) || !(opts.max_seconds >= 0) || !(opts.max_memory >= 0) || std::isinf(opts.max_work) ||
      std::isinf(opts.max_seconds) || std::isinf(opts.max_memory))
    throw InputError("", "{max_work}", "the work budget must be finite and positive, the time and memory budgets finite (0: none)");
  if (p.n_obs != m.n_obs() || p.n_actions != m.n_actions())
    throw InputError("", "", "policy was read for a different model");
  if (!(opts.prune_mass >= 0) || !std::isfinite(opts.prune_mass) || opts.prune_mass >= 1)
    throw InputError("", "{prune_mass}", "must be in [0, 1)", "use e.g. 1e-10");
  if (opts.prune_mass > 0) {
    if (opts.arithmetic == Arithmetic::Exact)
      throw InputError("", "{prune_mass}", "pruning leaves out probability, so the result is not exact",
                       "use {arithmetic interval} (certified enclosures widened by the bound)");
    if (opts.hessian)
      throw InputError("", "{prune_mass}", "has no bound for the Hessian", "drop {hessian} or {prune_mass}");
    if (opts.mode == Mode::Tree) throw InputError("", "{prune_mass}", "needs merged mode", "use {mode merged} (or auto)");
  }
  if (opts.hessian) {
    // Up to ten accumulators of D^2 entries each (an MPFI and a rational part, ~200 bytes).
    const double D = p.n_params(), budget = opts.max_memory > 0 ? opts.max_memory : default_max_memory();
    const double need = 10.0 * D * D * 200.0;
    if (need > budget)
      throw WorkRefused("the Hessian over " + std::to_string(p.n_params()) + " logits needs about " +
                        std::to_string(static_cast<long long>(need / 1048576)) + " MiB, over the memory budget of " +
                        std::to_string(static_cast<long long>(budget / 1048576)) +
                        " MiB; drop {hessian}, use a smaller memory K, or raise {max_memory}");
  }
  if (opts.merge_bits < 1 || opts.merge_bits > 52)
    throw InputError("", "{merge_bits}", "must be in [1, 52]", "use the default 40, or e.g. 16 for a faster, wider enclosure");
  if (opts.mode != Mode::Bounds && opts.merge_bits != EngineOptions{}.merge_bits)
    throw InputError("", "{merge_bits}", "only bounds mode merges beliefs on a grid", "add {mode bounds}, or drop {merge_bits}");
  if (opts.mode == Mode::Bounds) return evaluate_bounds(m, p, opts);
  double tree_nodes = 0;
  EngineOptions run = opts;
  WorkEstimate w;
  if (opts.prune_mass > 0) run.mode = Mode::Merged;
  if (run.mode != Mode::Merged) {
    w = estimate_work(m, p, opts.horizon);
    tree_nodes = static_cast<double>(w.tree_nodes);
    // the plan's mode without its merged probe: the probe's projection only informs a caller
    // that may change the mode (evaluate_auto); here the run goes on under its live guards
    if (opts.mode == Mode::Auto) run.mode = planned_mode(m, p, opts, w);
  }
  if (run.mode == Mode::Tree) {
    if (static_cast<double>(w.tree_nodes) > opts.max_work) {
      int fits = -1;
      long double cum = 0;
      for (std::size_t d = 0; d + 1 < w.sequences_per_depth.size(); ++d) {
        cum += w.sequences_per_depth[d];
        if (static_cast<double>(cum) <= opts.max_work) fits = static_cast<int>(d);
      }
      std::ostringstream msg;
      auto big = [](long double x) {
        std::ostringstream s;
        if (!(x < 1e300L))
          s << "more than 1e300";
        else
          s << static_cast<double>(x);
        return s.str();
      };
      msg << "tree mode at horizon " << opts.horizon << " needs " << big(w.tree_nodes) << " node expansions ("
          << big(w.sequences_per_depth.back()) << " sequences), over {max_work} "
          << opts.max_work << "; " << (fits >= 0 ? "horizon " + std::to_string(fits) + " fits, " : "")
          << "or use {mode merged}, or raise {max_work}";
      throw WorkRefused(msg.str());
    }
  }
  switch (opts.arithmetic) {
    case Arithmetic::Exact: return engine::enumerate_exact(m, p, run, tree_nodes);
    case Arithmetic::Interval:
      return opts.precision_bits <= 53 ? engine::enumerate_interval(m, p, run, tree_nodes)
                                       : engine::enumerate_mpfi(m, p, run, tree_nodes);
    case Arithmetic::Double: return engine::enumerate_double(m, p, run, tree_nodes);
  }
  throw std::logic_error("unknown arithmetic");
}

}  // namespace apx

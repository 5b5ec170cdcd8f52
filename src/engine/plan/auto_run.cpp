// `apx exact`'s auto (and apx.exact's in Python): the arithmetic, the mode and the precision,
// chosen for the caller (engine.hpp: evaluate_auto, evaluate_to_width).
#include <algorithm>
#include <cmath>
#include <sstream>

#include "apx/engine/engine.hpp"
#include "apx/common/error.hpp"
#include "apx/runtime/projection.hpp"

namespace apx {

namespace {
// The precision that should bring an interval run of width `width` at `bits` bits down to
// `target`: rounding widths scale as 2^-bits (measured: double intervals' 8.4e-15 predicted the
// width at 101 bits within a bit), so log2(width / target) more bits, and 2 to spare. MPFI
// carries a little more than asked (mpfi_working_bits), which only narrows the result.
int bits_for(double width, double target, int bits) {
  if (!(width < 1e300) || !(target > 0)) return 2 * std::max(bits, 64);  // no width to go by
  // capped before the cast: width / target can overflow (or be 0), and casting an infinite
  // double to int is undefined
  const double ratio = width / target;
  const double more = !(ratio > 0) ? 4.0 : std::isfinite(ratio) ? std::ceil(std::log2(ratio)) + 2 : 65536.0;
  return bits + static_cast<int>(std::clamp(more, 4.0, 65536.0));
}
}  // namespace

EngineResult evaluate_to_width(const Model& m, const Policy& p, EngineOptions& o, double width, int given_precision,
                               PrecisionChoice& choice, std::vector<std::string>* notes) {
  EngineResult r;
  // Without a given precision, a first pass in double intervals (H alone) measures the width
  // doubles reach, and the precision follows from it (bits_for) instead of a guess.
  if (given_precision <= 0 && width < 1e-12 && o.prune_mass == 0) {
    EngineOptions first = o;  // a plan made before this, at 128 bits, is closer to the final run's cost
    first.precision_bits = 53;
    first.gradient = first.hessian = false;
    first.progress = {};
    const EngineResult f = evaluate(m, p, first);
    choice.chosen = true;
    choice.first_seconds = f.seconds;
    choice.first_width = f.entropy.width();
    o.precision_bits = choice.first_width <= width ? 53 : bits_for(choice.first_width, width, 53);
  }
  for (;;) {
    r = evaluate(m, p, o);
    ++choice.runs;
    // Pruning adds up to pruned mass x log|S0| that no precision removes: only the
    // arithmetic's share is chased, and only down to a thousandth of pruning's.
    const double pruning = r.pruned_mass * std::log(static_cast<double>(m.initial_support.size())) /
                           (o.log2 ? std::log(2.0) : 1.0);
    const double arithmetic_share = r.entropy.width() - pruning;
    if (arithmetic_share <= std::max(width, 1e-3 * pruning) || o.precision_bits >= 4096) break;
    const int next = given_precision > 0 && o.precision_bits <= 53 ? given_precision
                                                                 : bits_for(arithmetic_share, width, o.precision_bits);
    if (next <= o.precision_bits) {  // a precision of 53 or less: double intervals were asked for, and they are done
      if (notes) {
        std::ostringstream n;
        n << "double intervals ({precision " << given_precision << "}) give width " << r.entropy.width() << ", wider than {width "
          << width << "}; a larger {precision} narrows it";
        notes->push_back(n.str());
      }
      break;
    }
    o.precision_bits = next;
  }
  return r;
}

AutoRun evaluate_auto(const Model& m, const Policy& p, EngineOptions o, const AutoRequest& request) {
  AutoRun run;
  auto note = [&](const std::string& text) {
    run.notes.push_back(text);
    if (request.on_note) request.on_note(text);
  };
  const bool exact_asked = !request.auto_arithmetic && o.arithmetic == Arithmetic::Exact;
  const bool double_asked = !request.auto_arithmetic && o.arithmetic == Arithmetic::Double;
  // The arithmetic the run starts in. Auto: the cheapest certified one that meets the width,
  // exact when the policy's probabilities are rational (and nothing is pruned), otherwise
  // double intervals when the width allows, then MPFI at rising precision (below).
  if (request.auto_arithmetic) {
    const bool exact = p.has_rational_probabilities() && o.prune_mass == 0;
    o.arithmetic = exact ? Arithmetic::Exact : Arithmetic::Interval;
    if (!exact && (request.width >= 1e-12 || o.prune_mass > 0)) o.precision_bits = 53;
  }
  // Auto mode's tree and merged runs are planned before they start, from counts (plan_mode):
  // past the plan's budgets, bounds mode runs if nothing needs the others (the posterior table,
  // pruning, exact arithmetic asked for); otherwise the run goes on under its live guards (a
  // projection can err; the guards count what was built), and a note says so.
  const bool bounds_ok = o.mode == Mode::Auto && !request.posterior && !exact_asked && o.prune_mass == 0;
  const std::string bounds_gives = bounds_mode_computes(o.hessian);
  const std::string bounds_what = double_asked ? "uncertified" : "certified, enclosures of about 1e-12";
  if (o.horizon == kInfiniteHorizon && o.mode == Mode::Auto && bounds_ok) o.mode = Mode::Bounds;  // nothing else reaches it
  if (o.mode == Mode::Auto) {
    const ModePlan plan = plan_mode(m, p, o);
    run.planned = true;
    run.plan = plan;
    const std::string keep = request.posterior    ? "{posterior} needs it"
                             : o.prune_mass > 0   ? "{prune_mass} needs it"
                                                  : "{arithmetic exact} was asked for";
    if (!plan.fits && bounds_ok) {
      note(plan.over + "; running bounds mode instead (" + bounds_gives + ", " + bounds_what + ")");
      o.mode = Mode::Bounds;
    } else if (!plan.fits) {
      note(plan.over + "; running it under the live guards, since " + keep + " ({mode bounds} computes " + bounds_gives +
           ")");
      o.mode = plan.mode;
    } else {
      o.mode = plan.mode;
      if (plan.probed && plan.projected_work > kPlanNoteWork)
        note(plan_projection_text(plan, o.horizon) + "; {mode bounds} computes " + bounds_gives + " far faster (" +
             bounds_what + ")");
    }
  }
  auto to_bounds = [&] {
    o.mode = Mode::Bounds;
    if (o.arithmetic == Arithmetic::Exact && request.auto_arithmetic)
      o.arithmetic = Arithmetic::Interval;  // bounds mode is certified by directed rounding, never exact
  };
  if (o.mode == Mode::Bounds) to_bounds();
  try {
    if (request.auto_arithmetic && o.mode != Mode::Bounds && o.arithmetic == Arithmetic::Interval) {
      std::vector<std::string> late;
      run.result = evaluate_to_width(m, p, o, request.width, request.given_precision, run.choice, &late);
      for (const auto& n : late) note(n);
    } else {
      run.result = evaluate(m, p, o);
    }
  } catch (const TimeLimitReached&) {
    throw;  // the user's wall-clock limit: the only outcome that depends on the machine, never a choice
  } catch (const WorkRefused& refused) {
    // The plan projects from short probes, and a projection can err short: a tree or merged run
    // it let through that then meets a budget (counts: classes, bytes) goes on in bounds mode.
    if (!bounds_ok || o.mode == Mode::Bounds) throw;
    note(refused.raw() + "; running bounds mode instead (" + bounds_gives + ", " + bounds_what + ")");
    to_bounds();
    run.choice = PrecisionChoice();
    run.result = evaluate(m, p, o);
  }
  for (const std::string& n : run.result.notes) note(n);
  return run;
}

}  // namespace apx

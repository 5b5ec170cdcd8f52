// Bounds mode's passes, one skeleton for every rule (run_passes): one pass rounded to nearest
// (uncertified), or a lower and an upper pass (certified), side by side or in turn; their
// values' enclosure in nats or bits; the counts; the checkpoint's failures named as its own.
// Internal to src/engine/bounds/.
#pragma once
#include <algorithm>
#include <chrono>
#include <cmath>
#include <exception>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <vector>

#include "apx/engine/bounds.hpp"
#include "apx/common/error.hpp"
#include "apx/model/model.hpp"
#include "apx/numbers/directed.hpp"
#include "apx/runtime/ranks.hpp"
#include "apx/runtime/run_control.hpp"
#include "apx/runtime/tasks.hpp"
#include "frontier.hpp"
#include "induction.hpp"

namespace apx::engine {

// Two passes, rounding down and up, side by side (threads >= 2) or in turn, on the one task
// runner (runtime/tasks.hpp): the first to fail stops the other, and its error is the one
// reported. Each pass runs under its own RoundingScope; report: whether the pass reports
// progress (side by side, the upper pass alone does).
//
// Over MPI ranks, side by side, a pass that meets its beliefs budget (BeliefsOverBudget, refused
// on every rank alike) does not stop its sibling: stopped mid-level, the sibling's ranks would
// leave its collectives at different points, and the run that follows (bounds from the levels
// that fit) would meet their stale messages. The sibling ends on its own; the refusal is
// rethrown once both have.
template <class LowerFn, class UpperFn>
void run_two_passes(int threads, LowerFn lower, UpperFn upper) {
  const bool side_by_side = threads >= 2;
  const bool hold_refusals = side_by_side && ranks::size() > 1;
  std::exception_ptr refused[2];
  run_tasks(side_by_side ? 2 : 1, 2, [&](std::size_t pass) {
    try {
      if (pass == 0) {
        const RoundingScope down(Dir::Down);
        lower(!side_by_side);
      } else {
        const RoundingScope up(Dir::Up);
        upper(true);
      }
    } catch (const BeliefsOverBudget&) {
      if (!hold_refusals) throw;
      refused[pass] = std::current_exception();
    }
  });
  for (const std::exception_ptr& e : refused)
    if (e) std::rethrow_exception(e);
}

// lower <= H <= upper (nats, from the two passes) into res, in bits when log2, each end
// rounded toward itself.
inline void entropy_enclosure(double lower, double upper, bool log2, BoundsResult& res) {
  double lo = std::max(lower, 0.0), hi = upper;
  const LogTable& table = log_table();
  {
    RoundingScope down(Dir::Down);
    if (log2) lo *= table.inv_ln2_lo;
  }
  {
    RoundingScope up(Dir::Up);
    if (log2) hi *= table.inv_ln2_hi;
  }
  res.lower = lo;
  res.upper = hi;
}

// The two passes' ends in order, as every run has them (an internal check: std::logic_error).
inline void check_passes_ordered(double lower, double upper) {
  if (!(lower <= upper)) throw std::logic_error("bounds mode: a lower pass above its upper pass");
}

// Runs a bounds computation. A resumed state is trusted once its checksum matches
// (level_file.hpp) and its arrays fit, but values changed behind a recomputed checksum (a
// crafted file) can still fail the run's own internal checks (std::logic_error), which no run
// from scratch does: such a failure is the checkpoint's, refused as a damaged checkpoint with
// its fix rather than reported as an internal error (found by fuzz_level).
template <class F>
auto resumable(const BoundsOptions& o, F&& run) {
  try {
    return run();
  } catch (const std::logic_error& e) {
    if (!o.checkpoint.enabled() || !o.checkpoint.resume) throw;
    throw InputError(o.checkpoint.file, "",
                     std::string("resumed into a state that fails the run's own checks (") + e.what() +
                         "): the checkpoint's values are not a run's",
                     "remove the checkpoint and start afresh without --resume");
  }
}

// A pass's bytes exchanged per step, added into the result's.
inline void add_exchanged(const std::vector<std::uint64_t>& pass, BoundsResult& res) {
  if (res.exchanged_per_step.size() < pass.size()) res.exchanged_per_step.resize(pass.size(), 0);
  for (std::size_t t = 0; t < pass.size(); ++t) res.exchanged_per_step[t] += pass[t];
}

// The common refusals of every rule.
inline void check_bounds_request(const Model& m, const BoundsOptions& o) {
  if (o.horizon < 0) throw InputError("", "{horizon}", "horizon must be >= 0");
  if (static_cast<long long>(m.n_states()) * static_cast<long long>(m.initial_support.size()) > 65535)
    throw WorkRefused("the belief pairs (s0, s) number over 65535; bounds mode stores them as 16-bit indices");
  if (m.n_actions() > 255) throw WorkRefused("over 255 actions; bounds mode stores an action in 8 bits");
}

template <Dir D>
using PassDir = std::integral_constant<Dir, D>;

// One bounds computation of a rule. pass(PassDir<D>(), report) runs the rule's pass in direction
// D and returns its result (a PassResult with the rule's own fields); nearest(r, res) adds the
// uncertified pass's extras to res, certified(lower, upper, res) the two passes'. The value's
// enclosure, the counts (the upper pass's, with both passes' bytes exchanged) and the time are
// this skeleton's.
template <class Pass, class Nearest, class Certified>
BoundsResult run_passes(const Model& m, const BoundsOptions& o, Pass&& pass, Nearest&& nearest, Certified&& certified) {
  return resumable(o, [&] {
    check_bounds_request(m, o);
    const auto t0 = std::chrono::steady_clock::now();
    BoundsResult res;
    auto counts = [&](const PassResult& r) {
      res.nodes_per_step = r.nodes_per_step;
      res.leaves = r.leaves;
      add_exchanged(r.exchanged, res);
    };
    if (!o.certified) {
      RoundingScope to_nearest(Dir::Nearest);
      auto r = pass(PassDir<Dir::Nearest>(), true);
      res.lower = res.upper = o.log2 ? r.value / std::log(2.0) : r.value;
      nearest(r, res);
      counts(r);
    } else {
      decltype(pass(PassDir<Dir::Down>(), false)) lower;
      decltype(pass(PassDir<Dir::Up>(), false)) upper;
      run_two_passes(
          o.threads, [&](bool report) { lower = pass(PassDir<Dir::Down>(), report); },
          [&](bool report) { upper = pass(PassDir<Dir::Up>(), report); });
      check_passes_ordered(lower.value, upper.value);
      entropy_enclosure(lower.value, upper.value, o.log2, res);
      certified(lower, upper, res);
      counts(upper);
      add_exchanged(lower.exchanged, res);
    }
    res.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return res;
  });
}

// Bounds at any horizon (frontier.hpp): the lower pass's largest lower end and the upper pass's
// smallest upper end, the upper at most log |S0|. The passes run side by side even on one thread
// asked for, since both watch --max-seconds and neither should spend it alone. pass(PassDir<D>(),
// report) runs one pass.
template <class Pass>
BoundsResult run_frontier(const Model& m, const BoundsOptions& o, Pass&& pass) {
  check_bounds_request(m, o);
  if (o.gradient || o.hessian || o.posterior || o.checkpoint.enabled())
    throw InputError("", "{horizon}",
                     "past the horizon that fits, bounds mode bounds H alone: no gradient, Hessian, posteriors or checkpoints",
                     "drop those options, or choose a horizon that fits");
  const auto t0 = std::chrono::steady_clock::now();
  BoundsResult res;
  FrontierPass lower, upper;
  if (!o.certified) {
    RoundingScope to_nearest(Dir::Nearest);
    lower = upper = pass(PassDir<Dir::Nearest>(), true);
  } else {
    run_two_passes(
        2, [&](bool) { lower = pass(PassDir<Dir::Down>(), false); }, [&](bool) { upper = pass(PassDir<Dir::Up>(), true); });
  }
  res.nodes_per_step = upper.nodes_per_step;  // the upper pass's counts, as run_passes reports
  const LogTable& table = log_table();
  double most = 0;  // log |S0|: no H(S0 | ...) exceeds it
  {
    RoundingScope up(Dir::Up);
    most = log_bound<Dir::Up>(static_cast<double>(m.initial_support.size()), table);
  }
  const double hi = std::min(upper.best_upper, most);
  if (o.certified) check_passes_ordered(lower.best_lower, hi);
  entropy_enclosure(lower.best_lower, std::max(hi, lower.best_lower), o.log2, res);
  FrontierReport& f = res.frontier;
  f.used = true;
  const std::size_t levels = std::min(lower.level_lower.size(), upper.level_upper.size());
  f.depth = static_cast<int>(levels) - 1;
  f.reached = lower.reached && upper.reached;
  f.cut_mass = upper.cut_mass;
  f.unexpanded = std::max(lower.unexpanded, upper.unexpanded);
  const FrontierPass& first = lower.level_lower.size() <= upper.level_upper.size() ? lower : upper;
  f.stopped = lower.stopped == upper.stopped ? lower.stopped : first.stopped;
  f.classes = o.future_class.empty() ? m.n_states() : *std::max_element(o.future_class.begin(), o.future_class.end()) + 1;
  for (std::size_t t = 0; t < levels; ++t) {
    BoundsResult level;
    entropy_enclosure(lower.level_lower[t], std::min(upper.level_upper[t], most), o.log2, level);
    f.level_lower.push_back(level.lower);
    f.level_upper.push_back(std::max(level.upper, level.lower));
  }
  res.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return res;
}

}  // namespace apx::engine

// Bounds mode's progress and guards, for one pass: the progress fraction from the levels'
// growth (projection.hpp), the user's wall-clock limit (--max-seconds, enforced while running,
// never a planning input) and the refusals by count (the distinct beliefs of a step, the
// edges' 32-bit indices: past them, the same refusal). Only the reporting pass reports and watches the clock.
// Internal to src/engine/bounds/.
#pragma once
#include <algorithm>
#include <chrono>
#include <string>
#include <vector>

#include "apx/engine/bounds.hpp"
#include "apx/common/error.hpp"
#include "apx/runtime/projection.hpp"
#include "apx/runtime/run_control.hpp"

namespace apx::engine {

class PassMonitor {
 public:
  // `run`: what a refusal calls the computation, in its command's words (too_many_beliefs)
  PassMonitor(const BoundsOptions& o, bool report, const char* run) : o_(o), report_(report), run_(run) {}

  // A pass of `horizon` begins: levels 1 .. horizon - 1 are to be built.
  void begin(int horizon) {
    start_ = std::chrono::steady_clock::now();
    steps_ = LevelProjection(std::max(1, horizon - 1));
  }
  // A resumed pass: the restored levels' times (level_seconds[t]: level t + 1, of nodes[t + 1]).
  void resumed(const std::vector<double>& level_seconds, const std::vector<std::uint64_t>& nodes) {
    for (std::size_t t = 0; t < level_seconds.size(); ++t) steps_.level_done(level_seconds[t], static_cast<double>(nodes[t + 1]));
    step_start_ = seconds();
  }
  // A frontier run (BoundsOptions::frontier): no step fractions.
  void frontier(bool spread) { frontier_ = true, frontier_spread_ = spread; }
  bool reports() const { return report_; }
  double seconds() const { return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count(); }

  // Step t + 1 is `within` (0..1) done; level t has `level_nodes` nodes. Progress, and the time
  // limit (TimeLimitReached); an interrupt (Ctrl-C) stops every pass.
  void at(int t, double within, std::size_t level_nodes, const char* stage) {
    throw_if_interrupted();
    if (frontier_) {  // both passes watch the limit (over ranks, between levels); the frontier reports its own progress
      if (!frontier_spread_ && o_.max_seconds > 0 && seconds() > o_.max_seconds)
        throw TimeLimitReached(time_limit_message("bounds mode", o_.horizon, seconds(), o_.max_seconds));
      return;
    }
    if (!report_) return;
    if (steps_.levels_done() < t) {  // step t finished: record it
      const double now = seconds();
      steps_.level_done(now - step_start_, static_cast<double>(level_nodes));
      step_start_ = now;
    }
    const double in_step = seconds() - step_start_;
    if (o_.progress) o_.progress(steps_.fraction(within, in_step), "step " + std::to_string(t + 1) + ": " + stage);
    if (o_.max_seconds > 0 && seconds() > o_.max_seconds)
      throw TimeLimitReached(time_limit_message("bounds mode", o_.horizon, seconds(), o_.max_seconds));
  }

  // A step of `count` distinct beliefs (per_rank: on the rank that holds the most) is refused
  // past --max-beliefs.
  void check_beliefs(int step, double count, bool per_rank) const {
    if (count > o_.max_beliefs) refuse(step, count, per_rank);
  }
  [[noreturn]] void refuse(int step, double count, bool per_rank) const {
    throw too_many_beliefs(run_, o_.horizon, step, count, true, o_.max_beliefs, o_.max_beliefs_name, per_rank, step);
  }

 private:
  const BoundsOptions& o_;
  bool report_;
  const char* run_;
  bool frontier_ = false, frontier_spread_ = false;
  std::chrono::steady_clock::time_point start_ = std::chrono::steady_clock::now();
  LevelProjection steps_{1};
  double step_start_ = 0;
};

}  // namespace apx::engine

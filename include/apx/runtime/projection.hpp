// Run-time projection for computations that build levels one after another (the merged
// engine, bounds mode, the backward induction), each level usually larger than the last.
//
// From the completed levels' durations d_0..d_k and sizes s_0..s_k the next levels are
// projected geometrically: d_{k+j} = d_k r^j, with r the last time ratio d_k / d_{k-1} when
// d_{k-1} is long enough to time (>= kTimedLevel seconds), else the last size ratio; r >= 1
// (levels rarely shrink, and a projection that errs should err long). The per-level cost grows
// faster than the size when jets fill up, so the time ratio is preferred where it is measurable.
// It gives progress fractions whose ETA is not fooled by growing levels, and nothing else:
// plans and refusals come from counts (CountProbe below), never from seconds.
#pragma once
#include <functional>
#include <string>
#include <utility>
#include <vector>

namespace apx {

class LevelProjection {
 public:
  static constexpr double kTimedLevel = 0.02;  // seconds

  // `levels`: how many levels the whole run builds.
  explicit LevelProjection(int levels) : levels_(levels) {}

  void level_done(double seconds, double size);
  int levels_done() const { return static_cast<int>(seconds_.size()); }
  double seconds_done() const;  // sum of the completed levels' durations

  // r above (1 before two levels are done).
  double growth() const;
  // The last size ratio alone (>= 1; 1 before two levels are done).
  double size_growth() const;

  // Seconds projected for the levels after the current one, `more` of them, when the current
  // level is projected to take `current`.
  double following(double current, int more) const;

  // The current level's projected duration when `within` (0..1) of it took `elapsed_in_level`.
  double current(double within, double elapsed_in_level) const;

  // The whole run's projected seconds, and the fraction of it done, at that point.
  double total(double within, double elapsed_in_level) const;
  double fraction(double within, double elapsed_in_level) const;


 private:
  int levels_;
  std::vector<double> seconds_, sizes_;
};

// What a run built, in counts that do not depend on the machine or its load: `work` (bytes of
// the states it built, every level summed: rational sizes included, so exact runs whose numbers
// grow cost more per state) and `size` (states: classes or beliefs). `seconds` is its wall time,
// for a printed estimate only: no decision reads it.
struct RunCounts {
  double work = 0, size = 0, seconds = 0;
};

// Runs at short horizons before the full one (auto mode's plan, optimize's auto), and the full
// horizon projected from their counts. Horizon h adds a_h = W(h) - W(h-1) work; beyond the last
// horizon run, each adds r times what the one before it added, r = max(a_h / a_{h-1},
// sqrt(a_h / a_{h-2})) (the second for growth that alternates, as imported models' observing and
// acting steps do), and r >= 1 (levels rarely shrink, and a projection that errs should err
// long); the same for the size.
struct CountProbe {
  std::vector<RunCounts> runs;  // [h]: the run at horizon h (0, 1, ..., horizon())
  int horizon() const { return static_cast<int>(runs.size()) - 1; }
  double projected_work(int T) const { return project(T, &RunCounts::work); }
  double projected_size(int T) const { return project(T, &RunCounts::size); }
  // Seconds at horizon T at the probe's own rate (its last run's seconds per work): printed
  // as "about N on this machine", never compared with anything.
  double estimated_seconds(int T) const;

 private:
  double project(int T, double RunCounts::*field) const;
};

// Runs `run` at horizons 0, 1, ... below `horizon` until one's work reaches `enough`, or the
// next is projected past 16 x `enough`: the same model and options probe the same horizons on
// every machine, under any load.
CountProbe probe_counts(int horizon, double enough, const std::function<RunCounts(int)>& run);

// "1835 s", "5.2e+07 s (about 1.6 years)": a projected duration for a message.
std::string seconds_text(double seconds);
// "about 113 s on this machine": an estimate for a note, never an input to a decision.
std::string estimate_text(double seconds);

}  // namespace apx

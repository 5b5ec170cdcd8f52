// Run-time projection for computations that build levels one after another (the merged
// engine, bounds mode, the backward induction), each level usually larger than the last.
//
// From the completed levels' durations d_0..d_k and sizes s_0..s_k the next levels are
// projected geometrically: d_{k+j} = d_k r^j, with r the last time ratio d_k / d_{k-1} when
// d_{k-1} is long enough to time (>= kTimedLevel seconds), else the last size ratio; r >= 1
// (levels rarely shrink, and a projection that errs should err long). The per-level cost grows
// faster than the size when jets fill up, so the time ratio is preferred where it is measurable.
// The same projection gives the refusals (max_seconds), auto mode's choice, and progress
// fractions whose ETA is not fooled by growing levels.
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
  // The last size ratio alone (>= 1; 1 before two levels are done), and the last size.
  double size_growth() const;
  double last_size() const { return sizes_.empty() ? 0.0 : sizes_.back(); }

  // Seconds projected for the levels after the current one, `more` of them, when the current
  // level is projected to take `current`.
  double following(double current, int more) const;

  // The current level's projected duration when `within` (0..1) of it took `elapsed_in_level`.
  double current(double within, double elapsed_in_level) const;

  // The whole run's projected seconds, and the fraction of it done, at that point.
  double total(double within, double elapsed_in_level) const;
  double fraction(double within, double elapsed_in_level) const;

  // Seconds projected for `more` levels beyond the completed ones (no level in progress).
  double beyond(int more) const;

  // How many levels, counted from the first, are projected to end within `budget` seconds.
  int levels_fitting(double budget, double within, double elapsed_in_level) const;

 private:
  int levels_;
  std::vector<double> seconds_, sizes_;
};

// A run timed at short horizons before the full one (auto mode's plan, optimize's auto): the
// run at horizons 0, 1, ... below `horizon`, until one takes a quarter second or the runs a
// second in all, or until `enough` (optional) says the probe so far suffices. `run(h)` returns
// {seconds, size}; level k is what horizon k adds to k - 1.
struct HorizonProbe {
  LevelProjection levels{1};
  int horizon = 0;     // the last horizon run
  double seconds = 0;  // its seconds
  double size = 0;     // its size
  double previous_seconds = -1;  // the horizon before it (-1: none)
  // Seconds projected for the full horizon T.
  double projected(int T) const { return seconds + levels.beyond(T - horizon); }
};
HorizonProbe probe_horizons(int horizon, const std::function<std::pair<double, double>(int)>& run,
                            const std::function<bool(const HorizonProbe&)>& enough = {});

// "1835 s", "5.2e+07 s (about 1.6 years)": a projected duration for a message.
std::string seconds_text(double seconds);

}  // namespace apx

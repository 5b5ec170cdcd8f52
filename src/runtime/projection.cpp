#include "apx/runtime/projection.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <sstream>

namespace apx {

void LevelProjection::level_done(double seconds, double size) {
  seconds_.push_back(std::max(0.0, seconds));
  sizes_.push_back(std::max(0.0, size));
}

double LevelProjection::seconds_done() const { return std::accumulate(seconds_.begin(), seconds_.end(), 0.0); }

double LevelProjection::size_growth() const {
  const std::size_t k = sizes_.size();
  const double r = k >= 2 && sizes_[k - 2] > 0 ? sizes_[k - 1] / sizes_[k - 2] : 1.0;
  return std::isfinite(r) ? std::max(1.0, r) : 1.0;
}

double LevelProjection::growth() const {
  const std::size_t k = seconds_.size();
  if (k < 2 || seconds_[k - 2] < kTimedLevel) return size_growth();
  const double r = seconds_[k - 1] / seconds_[k - 2];
  return std::isfinite(r) ? std::max(1.0, r) : 1.0;
}

double LevelProjection::following(double current, int more) const {
  const double r = growth();
  double sum = 0, d = current;
  for (int j = 0; j < more; ++j) {
    d *= r;
    sum += d;
    if (!std::isfinite(sum)) return HUGE_VAL;
  }
  return sum;
}

double LevelProjection::current(double within, double elapsed_in_level) const {
  const double from_last = seconds_.empty() ? 0.0 : seconds_.back() * growth();
  // the rate inside the level once a tenth of it is done, the previous level's growth before
  const double from_rate = within >= 0.1 ? elapsed_in_level / within : 0.0;
  return std::max({elapsed_in_level, within >= 0.1 ? from_rate : from_last});
}

double LevelProjection::total(double within, double elapsed_in_level) const {
  const double cur = current(within, elapsed_in_level);
  const int more = std::max(0, levels_ - levels_done() - 1);
  return seconds_done() + cur + following(cur, more);
}

double LevelProjection::fraction(double within, double elapsed_in_level) const {
  const double t = total(within, elapsed_in_level);
  if (!(t > 0) || !std::isfinite(t)) return static_cast<double>(levels_done()) / std::max(1, levels_);
  return std::clamp((seconds_done() + elapsed_in_level) / t, 0.0, 1.0);
}

double CountProbe::project(int T, double RunCounts::*field) const {
  const int h = horizon();
  if (h < 0) return 0;
  if (T <= h) return runs[std::max(0, T)].*field;
  double total = runs[h].*field;
  auto added_at = [&](int k) { return k >= 1 ? runs[k].*field - runs[k - 1].*field : runs[0].*field; };
  double added = added_at(h);
  const double before = h >= 1 ? added_at(h - 1) : 0, two_before = h >= 2 ? added_at(h - 2) : 0;
  // the last ratio, or the last two steps' mean ratio when larger: imported models alternate
  // observing and acting steps, whose growth alternates too
  double r = before > 0 ? added / before : 1.0;
  if (two_before > 0) r = std::max(r, std::sqrt(added / two_before));
  if (!std::isfinite(r) || r < 1) r = 1;
  added = std::max(added, 0.0);
  for (int k = h + 1; k <= T; ++k) {
    added *= r;
    total += added;
    if (!std::isfinite(total)) return HUGE_VAL;
  }
  return total;
}

double CountProbe::estimated_seconds(int T) const {
  if (runs.empty() || !(runs.back().work > 0)) return 0;
  return projected_work(T) * runs.back().seconds / runs.back().work;
}

CountProbe probe_counts(int horizon, double enough, const std::function<RunCounts(int)>& run) {
  CountProbe probe;
  for (int h = 0; h < horizon; ++h) {
    if (h >= 1 && probe.projected_work(h) > 16 * enough) break;
    probe.runs.push_back(run(h));
    if (probe.runs.back().work >= enough) break;
  }
  return probe;
}

std::string estimate_text(double seconds) {
  return (seconds < 1e15 ? "about " : "") + seconds_text(seconds) + " on this machine";
}

std::string seconds_text(double seconds) {
  std::ostringstream s;
  if (!(seconds < 1e15)) return "more than 1e15 s";
  if (seconds < 1e6) {
    s << static_cast<long long>(std::ceil(seconds)) << " s";
  } else {
    s.precision(2);
    s << seconds << " s";
  }
  auto about = [&](double n, const char* unit) {
    std::ostringstream a;
    a.precision(n < 10 ? 2 : 3);
    a << " (about " << n << " " << unit << ")";
    return a.str();
  };
  if (seconds >= 86400 * 365.0)
    s << about(seconds / (86400 * 365.0), "years");
  else if (seconds >= 86400)
    s << about(seconds / 86400, "days");
  else if (seconds >= 3600)
    s << about(seconds / 3600, "hours");
  return s.str();
}

}  // namespace apx

// The estimates plans are made from: the exact work estimate (estimate_work), and projection.hpp's
// LevelProjection (progress fractions and ETAs) and CountProbe (the plans' projections, from counts).
#include <catch2/catch.hpp>

#include <cmath>
#include <vector>

#include "apx/engine/engine.hpp"
#include "apx/runtime/projection.hpp"
#include "helpers.hpp"

using namespace apx;
using namespace apx::test;

TEST_CASE("projection: the time ratio of timed levels, else the size ratio, never below 1", "[estimate]") {
  LevelProjection p(6);
  CHECK(p.growth() == 1.0);
  p.level_done(0.001, 10);
  p.level_done(0.004, 70);  // the previous level is too short to time: sizes decide (7)
  CHECK(p.growth() == Approx(7.0));
  p.level_done(0.1, 300);  // timed previous level (0.004 s < 0.02 s): still sizes (300 / 70)
  CHECK(p.growth() == Approx(300.0 / 70));
  p.level_done(1.0, 600);  // timed (0.1 s): time ratio 10, not the size ratio 2
  CHECK(p.growth() == Approx(10.0));
  LevelProjection shrinking(4);
  shrinking.level_done(1.0, 100);
  shrinking.level_done(0.5, 50);
  CHECK(shrinking.growth() == 1.0);  // levels rarely shrink: the projection errs long
}

TEST_CASE("projection: totals, fractions and the levels that fit a budget", "[estimate]") {
  LevelProjection p(5);
  p.level_done(1.0, 1);
  p.level_done(2.0, 2);  // ratio 2: the next levels 4, 8, 16
  // no level in progress: the third is projected at 4 s, then 8 s
  CHECK(p.total(0, 0) == Approx(1 + 2 + 4 + 8 + 16));
  // half of the third level done in 1 s: its rate says 2 s, then 4 s and 8 s
  CHECK(p.total(0.5, 1.0) == Approx(1 + 2 + 2 + 4 + 8));
  CHECK(p.fraction(0.5, 1.0) == Approx(4.0 / 17));
}

TEST_CASE("count probe: horizons added grow by the last ratio, never below 1; the probe stops by counts", "[estimate]") {
  apx::CountProbe p;
  p.runs = {{10, 1, 0.5}, {30, 3, 9.0}, {90, 9, 0.1}};  // adds 20 then 60: ratio 3; the seconds are noise
  CHECK(p.horizon() == 2);
  CHECK(p.projected_work(1) == 30);                  // a horizon run is its own count
  CHECK(p.projected_work(4) == Approx(90 + 180 + 540));
  CHECK(p.projected_size(3) == Approx(9 + 18));
  CHECK(p.estimated_seconds(3) == Approx(270 * 0.1 / 90));  // the last run's rate, printed only
  apx::CountProbe shrinking;
  shrinking.runs = {{100, 1, 0}, {150, 2, 0}, {160, 3, 0}};  // adds 50 then 10: ratio 1 (errs long)
  CHECK(shrinking.projected_work(5) == Approx(160 + 3 * 10));
  // growth that alternates (6, 1, 6, 1: an imported model's observing and acting steps): the
  // two steps' mean ratio sqrt(6), not the last ratio 1
  apx::CountProbe alternating;
  alternating.runs = {{10, 10, 0}, {70, 70, 0}, {130, 130, 0}, {490, 490, 0}, {850, 850, 0}};
  CHECK(alternating.projected_size(5) == Approx(850 + 360 * std::sqrt(6.0)));
  // probe_counts: runs horizons until one builds `enough`; the same counts, the same horizons
  std::vector<int> ran;
  auto run = [&](int h) {
    ran.push_back(h);
    const double w = 100.0 * std::pow(4.0, h);
    return apx::RunCounts{w, w / 10, h == 1 ? 1e6 : 0.0};  // a slow run (load) changes nothing
  };
  const apx::CountProbe probe = apx::probe_counts(20, 5000, run);
  CHECK(ran == std::vector<int>{0, 1, 2, 3});  // 6400 >= 5000
  CHECK(probe.horizon() == 3);
  ran.clear();
  apx::probe_counts(2, 1e12, run);
  CHECK(ran == std::vector<int>{0, 1});  // below the horizon only
  ran.clear();
  // a horizon projected past 16 x enough is not run: 100, 1e4 (ratio 100), next projected 1e6
  apx::probe_counts(20, 5e4, [&](int h) {
    ran.push_back(h);
    return apx::RunCounts{std::pow(100.0, h + 1), 1, 0};
  });
  CHECK(ran == std::vector<int>{0, 1});
}

TEST_CASE("projection: seconds_text names large durations", "[estimate]") {
  CHECK(apx::seconds_text(12.2) == "13 s");
  CHECK(apx::seconds_text(7200) == "7200 s (about 2 hours)");
  CHECK(apx::seconds_text(1e20) == "more than 1e15 s");
  CHECK(apx::seconds_text(86400 * 3.5).find("about 3.5 days") != std::string::npos);
}

TEST_CASE("the work estimate counts the sequences exactly", "[estimate]") {
  Model m = load_model(model_path("memory2.json"));
  Policy p = load_policy(model_path("memory2-policy.json"), m);
  for (int T = 0; T <= 4; ++T) {
    WorkEstimate w = estimate_work(m, p, T);
    EngineResult r = evaluate(m, p, options(T, Arithmetic::Double, Mode::Tree));
    CHECK(w.exact);
    CHECK(std::to_string(static_cast<unsigned long long>(w.sequences_per_depth.back())) == r.sequences);
  }
}

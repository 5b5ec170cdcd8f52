// LevelProjection (projection.hpp): the geometric projection behind refusals, auto mode and ETAs.
#include <catch2/catch.hpp>

#include "apx/projection.hpp"

using apx::LevelProjection;

TEST_CASE("projection: the time ratio of timed levels, else the size ratio, never below 1", "[modes]") {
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

TEST_CASE("projection: totals, fractions and the levels that fit a budget", "[modes]") {
  LevelProjection p(5);
  p.level_done(1.0, 1);
  p.level_done(2.0, 2);  // ratio 2: the next levels 4, 8, 16
  CHECK(p.beyond(3) == Approx(4.0 + 8.0 + 16.0));
  // no level in progress: the third is projected at 4 s, then 8 s
  CHECK(p.total(0, 0) == Approx(1 + 2 + 4 + 8 + 16));
  // half of the third level done in 1 s: its rate says 2 s, then 4 s and 8 s
  CHECK(p.total(0.5, 1.0) == Approx(1 + 2 + 2 + 4 + 8));
  CHECK(p.fraction(0.5, 1.0) == Approx(4.0 / 17));
  CHECK(p.levels_fitting(7.0, 0, 0) == 3);   // 1 + 2 + 4
  CHECK(p.levels_fitting(6.9, 0, 0) == 2);
  CHECK(p.levels_fitting(1e9, 0, 0) == 5);
  CHECK(p.levels_fitting(0.5, 0, 0) == 0);
}

TEST_CASE("projection: seconds_text names large durations", "[modes]") {
  CHECK(apx::seconds_text(12.2) == "13 s");
  CHECK(apx::seconds_text(7200) == "7200 s (about 2 hours)");
  CHECK(apx::seconds_text(1e20) == "more than 1e15 s");
  CHECK(apx::seconds_text(86400 * 3.5).find("about 3.5 days") != std::string::npos);
}

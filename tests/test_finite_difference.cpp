// Gradient and Hessian against certified central differences of H (MPFI enclosures of H at
// theta +- h, so the difference quotient itself is certified; only the O(h^2) truncation remains).
#include <catch2/catch.hpp>

#include "apx/claims/random_model.hpp"
#include "helpers.hpp"

using namespace apx;
using namespace apx::test;

namespace {
EngineOptions fine(int T, bool hessian) {
  EngineOptions o = options(T, Arithmetic::Interval, Mode::Merged, 1, hessian);
  o.precision_bits = 160;
  return o;
}
// [lower, upper] of (b - a) / (2h) from two enclosures.
std::pair<Rational, Rational> quotient(const Enclosure& plus, const Enclosure& minus, const Rational& h) {
  return {(lower_q(plus) - upper_q(minus)) / (2 * h), (upper_q(plus) - lower_q(minus)) / (2 * h)};
}
}  // namespace

TEST_CASE("gradient and Hessian match certified central differences of H", "[finite-difference]") {
  const Rational h(1, 1000000);           // truncation error ~ h^2 |H'''| / 6
  const Rational tolerance(1, 1000000000);  // 1e-9: far above h^2 = 1e-12, far below the entries
  for (std::uint64_t seed : {3u, 8u, 21u}) {
    Model m = random_model(seed, RandomModelSpec{3, 2, 2, 0.25, 6});
    Policy p = random_policy(seed, m, 1, true);
    const int T = 2;
    EngineResult base = evaluate(m, p, fine(T, true));
    const int D = p.n_params();
    for (int i = 0; i < D; ++i) {
      Policy pp = p, pm = p;
      pp.values[i / m.n_actions()][i % m.n_actions()] += h;
      pm.values[i / m.n_actions()][i % m.n_actions()] -= h;
      EngineResult rp = evaluate(m, pp, fine(T, false)), rm = evaluate(m, pm, fine(T, false));
      auto [lo, hi] = quotient(rp.entropy, rm.entropy, h);
      INFO("seed " << seed << " parameter " << i << " gradient [" << base.gradient[i].lower << ", " << base.gradient[i].upper
                   << "] difference quotient [" << lo.convert_to<double>() << ", " << hi.convert_to<double>() << "]");
      CHECK(hi - lo < Rational(1, 1000000000000LL));  // the quotient is tight: the enclosures are
      CHECK(lower_q(base.gradient[i]) - tolerance <= hi);
      CHECK(lo <= upper_q(base.gradient[i]) + tolerance);
      for (int k = 0; k < D; ++k) {
        auto [hlo, hhi] = quotient(rp.gradient[k], rm.gradient[k], h);
        const Enclosure& e = base.hessian[static_cast<std::size_t>(i) * D + k];
        INFO("Hessian (" << i << "," << k << ") [" << e.lower << ", " << e.upper << "] vs [" << hlo.convert_to<double>()
                         << ", " << hhi.convert_to<double>() << "]");
        CHECK(lower_q(e) - tolerance <= hhi);
        CHECK(hlo <= upper_q(e) + tolerance);
      }
    }
  }
}

TEST_CASE("a finite-difference check catches a wrong derivative", "[finite-difference]") {
  // The same comparison, fed a gradient entry shifted by 1e-6, must fail: the test can fail.
  Model m = random_model(3, RandomModelSpec{3, 2, 2, 0.25, 6});
  Policy p = random_policy(3, m, 1, true);
  const Rational h(1, 1000000), tolerance(1, 1000000000);
  EngineResult base = evaluate(m, p, fine(2, false));
  Policy pp = p, pm = p;
  pp.values[0][0] += h;
  pm.values[0][0] -= h;
  auto [lo, hi] = quotient(evaluate(m, pp, fine(2, false)).entropy, evaluate(m, pm, fine(2, false)).entropy, h);
  Rational wrong = lower_q(base.gradient[0]) + Rational(1, 1000000);
  CHECK_FALSE((wrong - tolerance <= hi && lo <= wrong + tolerance));
}

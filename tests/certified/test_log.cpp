// The certified logarithm (numbers/log.hpp, src/numbers/log.cpp): its bounds enclose log x
// against 400-bit references, on both sides of every table cell's start, across binades, at
// the precisions the series serves and above them (MPFR's logarithm), in MPFI and in double
// intervals; and they are tight to the contract: at most 16 units of 2^-p max(1, |log x|)
// beyond the correctly rounded enclosure.
#include <catch2/catch.hpp>

#include <cfloat>
#include <cmath>
#include <limits>
#include <vector>

#include "apx/numbers/interval.hpp"
#include "apx/numbers/log.hpp"

using namespace apx;

namespace {

// mpfr_t with a destructor.
struct Fr {
  mpfr_t v;
  explicit Fr(mpfr_prec_t p) { mpfr_init2(v, p); }
  ~Fr() { mpfr_clear(v); }
  Fr(const Fr&) = delete;
  Fr& operator=(const Fr&) = delete;
};

// The excess width of [lo, hi] over [ref_lo, ref_hi] in units of 2^-p max(1, |ref|).
double excess_units(mpfr_srcptr lo, mpfr_srcptr hi, mpfr_srcptr ref_lo, mpfr_srcptr ref_hi, long p) {
  Fr a(600), b(600);
  mpfr_sub(a.v, hi, lo, MPFR_RNDN);
  mpfr_sub(b.v, ref_hi, ref_lo, MPFR_RNDN);
  mpfr_sub(a.v, a.v, b.v, MPFR_RNDN);
  const double scale = std::max({1.0, std::fabs(mpfr_get_d(ref_lo, MPFR_RNDN)), std::fabs(mpfr_get_d(ref_hi, MPFR_RNDN))});
  return std::ldexp(mpfr_get_d(a.v, MPFR_RNDN) / scale, static_cast<int>(p));
}

// Points and narrow intervals at precision p: table cell starts and their neighbours in
// several binades, 1 and its neighbours, extreme exponents, and pseudo-random values.
std::vector<std::pair<double, int>> test_points() {  // (value or mantissa, binade shift)
  std::vector<std::pair<double, int>> v;
  for (int E : {-1000, -60, -2, -1, 0, 1, 7, 900})
    for (int k = 0; k < 256; k += 17) v.push_back({1.0 + k / 256.0, E});
  for (int E : {-1, 0}) v.push_back({255.0 / 256.0 + 1.0, E});
  std::uint64_t s = 12345;
  for (int i = 0; i < 300; ++i) {
    s = s * 6364136223846793005ULL + 1442695040888963407ULL;
    v.push_back({1.0 + static_cast<double>(s >> 11) * 0x1p-53, static_cast<int>((s >> 3) % 120) - 100});
  }
  return v;
}

}  // namespace

TEST_CASE("log_bound and log_enclosure(Mpfi) enclose log x, within 16 units of 2^-p max(1, |log x|)", "[numbers]") {
  for (long p : {53L, 64L, 92L, 128L, 200L, 256L, 300L}) {
    double worst = 0;
    int checked = 0;
    for (const auto& [mant, E] : test_points())
      for (int nudge : {-1, 0, 1})         // the point itself and a neighbour on each side
        for (int width_ulps : {0, 1, 1000}) {  // a point, an ulp wide, a thousand ulps wide
          Fr lo(p), hi(p);
          mpfr_set_d(lo.v, mant, MPFR_RNDN);
          mpfr_mul_2si(lo.v, lo.v, E, MPFR_RNDN);
          if (nudge < 0) mpfr_nextbelow(lo.v);
          if (nudge > 0) mpfr_nextabove(lo.v);
          mpfr_set(hi.v, lo.v, MPFR_RNDN);
          for (int u = 0; u < width_ulps; ++u) mpfr_nextabove(hi.v);
          Mpfi x;
          mpfi_set_prec(x.backend().data(), p);
          mpfi_interv_fr(x.backend().data(), lo.v, hi.v);
          const Mpfi l = log_enclosure(x);
          Fr ref_lo(400), ref_hi(400);
          mpfr_log(ref_lo.v, lo.v, MPFR_RNDD);
          mpfr_log(ref_hi.v, hi.v, MPFR_RNDU);
          const mpfi_t& lv = l.backend().data();
          INFO("p " << p << " x " << mant << " * 2^" << E << " nudge " << nudge << " width " << width_ulps << " ulps");
          REQUIRE(mpfi_get_prec(lv) == p);
          REQUIRE(mpfr_cmp(&lv->left, ref_lo.v) <= 0);
          REQUIRE(mpfr_cmp(&lv->right, ref_hi.v) >= 0);
          // the correctly rounded enclosure at p bits, and the excess over it
          Fr cr_lo(p), cr_hi(p);
          mpfr_log(cr_lo.v, lo.v, MPFR_RNDD);
          mpfr_log(cr_hi.v, hi.v, MPFR_RNDU);
          worst = std::max(worst, excess_units(&lv->left, &lv->right, cr_lo.v, cr_hi.v, p));
          ++checked;
        }
    INFO("p " << p << ": worst excess " << worst << " units over " << checked << " enclosures");
    CHECK(worst <= 16);
  }
}

TEST_CASE("log_enclosure(Mpfi): at 1 exactly 0, unbounded below where lo <= 0, and the Rational overload agrees", "[numbers]") {
  const MpfiPrecision precision(128);
  Mpfi one(1);
  const Mpfi l1 = log_enclosure(one);
  CHECK(mpfr_zero_p(&l1.backend().data()->left));
  CHECK(mpfr_zero_p(&l1.backend().data()->right));
  Mpfi z;
  mpfi_interv_si(z.backend().data(), 0, 1);
  CHECK(mpfr_inf_p(&log_enclosure(z).backend().data()->left));
  // log_enclosure(q, bits) is the Mpfi one on q's enclosure at the working bits
  const Rational q(2, 7);
  const Mpfi viaq = log_enclosure(q, 100);
  Mpfi x;
  mpfi_set_prec(x.backend().data(), mpfi_working_bits(100));
  mpfi_set_q(x.backend().data(), q.backend().data());
  const Mpfi direct = log_enclosure(x);
  CHECK(mpfr_equal_p(&viaq.backend().data()->left, &direct.backend().data()->left));
  CHECK(mpfr_equal_p(&viaq.backend().data()->right, &direct.backend().data()->right));
}

TEST_CASE("log_enclosure(DInterval) encloses log x, within 16 units of 2^-53 max(1, |log x|), with or without the Protector", "[numbers]") {
  const double inf = std::numeric_limits<double>::infinity();
  std::vector<std::pair<double, double>> cases = {{1, 1}, {0.5, 0.5}, {1 - 0x1p-53, 1}, {DBL_MIN, DBL_MIN},
                                                  {4.9406564584124654e-324, 4.9406564584124654e-324},  // the least subnormal
                                                  {1e-310, 2e-310}, {DBL_MAX, DBL_MAX}, {1e-10, 1e10}, {0.75, 1.5},
                                                  {1.9999999999999998, 2.0000000000000004}};
  for (const auto& [mant, E] : test_points()) {
    if (E < -1000 || E > 900) continue;
    const double x = std::ldexp(mant, E);
    cases.push_back({x, x});
    cases.push_back({x, std::nextafter(x, inf)});
    cases.push_back({std::nextafter(x, 0.0), x * (1 + 1e-12)});
  }
  double worst = 0;
  for (const auto& [lo, hi] : cases) {
    const DInterval x(lo, hi);
    DInterval l;
    {
      const DInterval::Protector upward;
      l = log_enclosure(x);
    }
    const DInterval unprotected = log_enclosure(x);  // sets the rounding itself
    INFO("[" << lo << ", " << hi << "]");
    CHECK(unprotected.inf() == l.inf());
    CHECK(unprotected.sup() == l.sup());
    Fr flo(64), fhi(64), ref_lo(400), ref_hi(400), cr_lo(53), cr_hi(53), rl(64), rh(64);
    mpfr_set_d(flo.v, lo, MPFR_RNDN);
    mpfr_set_d(fhi.v, hi, MPFR_RNDN);
    mpfr_log(ref_lo.v, flo.v, MPFR_RNDD);
    mpfr_log(ref_hi.v, fhi.v, MPFR_RNDU);
    REQUIRE(mpfr_cmp_d(ref_lo.v, l.inf()) >= 0);
    REQUIRE(mpfr_cmp_d(ref_hi.v, l.sup()) <= 0);
    mpfr_log(cr_lo.v, flo.v, MPFR_RNDD);
    mpfr_log(cr_hi.v, fhi.v, MPFR_RNDU);
    mpfr_set_d(rl.v, l.inf(), MPFR_RNDN);
    mpfr_set_d(rh.v, l.sup(), MPFR_RNDN);
    worst = std::max(worst, excess_units(rl.v, rh.v, cr_lo.v, cr_hi.v, 53));
  }
  INFO("worst excess " << worst << " units over " << cases.size() << " enclosures");
  CHECK(worst <= 16);
  // where log is unbounded or undefined
  const DInterval::Protector upward;
  const DInterval a = log_enclosure(DInterval(0, 2));
  CHECK(a.inf() == -inf);
  CHECK(a.sup() >= std::log(2.0));
  const DInterval b = log_enclosure(DInterval(-1, 0));
  CHECK(b.inf() == -inf);
  CHECK(b.sup() == inf);
  const DInterval c = log_enclosure(DInterval(1, inf));
  CHECK(c.inf() <= 0);
  CHECK(c.sup() == inf);
}

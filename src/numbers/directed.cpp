#include "apx/numbers/directed.hpp"

#include <stdexcept>

namespace apx {

double round_rational(const Rational& q, Dir d) {
  mpfr_t r;
  mpfr_init2(r, 53);
  mpfr_set_q(r, q.backend().data(), mpfr_rounding(d));
  const double v = mpfr_get_d(r, mpfr_rounding(d));  // rounds again only below the normal range, the same way
  mpfr_clear(r);
  return v;
}

namespace {
LogTable make_log_table() {
  LogTable t;
  mpfr_t x;
  mpfr_init2(x, 128);
  for (int k = 0; k < 256; ++k) {
    mpfr_set_ui(x, 256 + k, MPFR_RNDN);  // exact
    mpfr_div_ui(x, x, 256, MPFR_RNDN);   // exact: a power of two
    mpfr_log(x, x, MPFR_RNDD);
    t.lo[k] = mpfr_get_d(x, MPFR_RNDD);
    mpfr_set_ui(x, 256 + k, MPFR_RNDN);
    mpfr_div_ui(x, x, 256, MPFR_RNDN);
    mpfr_log(x, x, MPFR_RNDU);
    t.hi[k] = mpfr_get_d(x, MPFR_RNDU);
  }
  mpfr_const_log2(x, MPFR_RNDD);
  t.ln2_lo = mpfr_get_d(x, MPFR_RNDD);
  mpfr_const_log2(x, MPFR_RNDU);
  t.ln2_hi = mpfr_get_d(x, MPFR_RNDU);
  mpfr_const_log2(x, MPFR_RNDU);
  mpfr_ui_div(x, 1, x, MPFR_RNDD);
  t.inv_ln2_lo = mpfr_get_d(x, MPFR_RNDD);
  mpfr_const_log2(x, MPFR_RNDD);
  mpfr_ui_div(x, 1, x, MPFR_RNDU);
  t.inv_ln2_hi = mpfr_get_d(x, MPFR_RNDU);
  mpfr_clear(x);
  return t;
}
}  // namespace

const LogTable& log_table() {
  static const LogTable t = make_log_table();
  return t;
}

std::pair<double, double> directed_log(double x) {
  if (!(x > 0) || !std::isfinite(x)) throw std::invalid_argument("directed_log: x must be finite and > 0");
  const LogTable& t = log_table();
  double lo, hi;
  {
    RoundingScope down(Dir::Down);
    lo = log_bound<Dir::Down>(x, t);
  }
  {
    RoundingScope up(Dir::Up);
    hi = log_bound<Dir::Up>(x, t);
  }
  return {lo, hi};
}

}  // namespace apx

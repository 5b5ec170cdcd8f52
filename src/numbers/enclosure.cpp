#include "apx/numbers/mpfi.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

namespace apx {

namespace {
std::string mpfr_decimal(const mpfr_t x, int digits, mpfr_rnd_t rnd) {
  if (mpfr_nan_p(x)) return "nan";
  if (mpfr_inf_p(x)) return mpfr_sgn(x) > 0 ? "inf" : "-inf";
  if (mpfr_zero_p(x)) return "0";
  mpfr_exp_t e = 0;
  char* s = mpfr_get_str(nullptr, &e, 10, static_cast<size_t>(digits), x, rnd);
  std::string d = s;
  mpfr_free_str(s);
  bool neg = !d.empty() && d[0] == '-';
  if (neg) d = d.substr(1);
  while (d.size() > 1 && d.back() == '0') d.pop_back();
  std::string out;
  long ex = static_cast<long>(e);  // value = 0.d * 10^e
  if (ex > -6 && ex <= 21) {
    if (ex <= 0)
      out = "0." + std::string(static_cast<size_t>(-ex), '0') + d;
    else if (static_cast<long>(d.size()) <= ex)
      out = d + std::string(static_cast<size_t>(ex - static_cast<long>(d.size())), '0');
    else
      out = d.substr(0, static_cast<size_t>(ex)) + "." + d.substr(static_cast<size_t>(ex));
  } else {
    out = d.substr(0, 1) + (d.size() > 1 ? "." + d.substr(1) : "") + "e" + std::to_string(ex - 1);
  }
  return neg ? "-" + out : out;
}
}  // namespace

Enclosure enclosure_from_mpfr(const mpfr_t lo, const mpfr_t hi, int digits) {
  Enclosure e;
  e.lower = mpfr_decimal(lo, digits, MPFR_RNDD);
  e.upper = mpfr_decimal(hi, digits, MPFR_RNDU);
  e.lo = mpfr_get_d(lo, MPFR_RNDD);
  e.hi = mpfr_get_d(hi, MPFR_RNDU);
  mpfr_t w;
  mpfr_init2(w, 64);
  mpfr_sub(w, hi, lo, MPFR_RNDU);
  e.width_up = mpfr_get_d(w, MPFR_RNDU);
  if (e.width_up == 0) e.width_up = 0;  // 0 - 0 may come out as -0 ("width -0" on an exact 0)
  mpfr_clear(w);
  return e;
}

Enclosure enclosure_of(const Mpfi& x) {
  const mpfi_t& v = x.backend().data();
  int digits = static_cast<int>(mpfi_get_prec(v) * 0.30102999566398120) + 2;
  mpfr_t lo, hi;
  mpfr_init2(lo, mpfi_get_prec(v));
  mpfr_init2(hi, mpfi_get_prec(v));
  mpfi_get_left(lo, v);
  mpfi_get_right(hi, v);
  // Printed digits follow the width: three beyond the first digit where lower and upper may
  // differ (at least 17), so a wide enclosure at high precision does not print hundreds of
  // digits that say nothing. Rounding stays outward, so the printed enclosure still holds.
  mpfr_t w;
  mpfr_init2(w, 64);
  mpfr_sub(w, hi, lo, MPFR_RNDU);
  const double width = mpfr_get_d(w, MPFR_RNDU);
  mpfr_clear(w);
  const double magnitude = std::max(std::fabs(mpfr_get_d(lo, MPFR_RNDD)), std::fabs(mpfr_get_d(hi, MPFR_RNDU)));
  // magnitude / width overflows to inf for a tiny width (then every digit is kept): casting inf
  // to int is undefined (found by UndefinedBehaviorSanitizer)
  const double ratio = width > 0 && std::isfinite(width) ? magnitude / width : 0.0;
  if (ratio > 0 && std::isfinite(ratio))
    digits = std::clamp(static_cast<int>(std::min(std::ceil(std::log10(ratio)), 1e6)) + 3, 17, digits);
  Enclosure e = enclosure_from_mpfr(lo, hi, digits);
  mpfr_clear(lo);
  mpfr_clear(hi);
  return e;
}

Enclosure enclosure_of_bounds(double lo_d, double hi_d) {
  mpfr_t lo, hi;
  mpfr_init2(lo, 53);
  mpfr_init2(hi, 53);
  mpfr_set_d(lo, lo_d, MPFR_RNDD);
  mpfr_set_d(hi, hi_d, MPFR_RNDU);
  Enclosure e = enclosure_from_mpfr(lo, hi, 17);
  mpfr_clear(lo);
  mpfr_clear(hi);
  return e;
}

Enclosure enclosure_of(double x) {
  if (x == 0) x = 0.0;  // print "0", not "-0"
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.17g", x);
  Enclosure e;
  e.lower = e.upper = buf;
  e.lo = e.hi = x;
  return e;
}

}  // namespace apx

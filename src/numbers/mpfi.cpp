#include "apx/numbers/mpfi.hpp"

#include <cmath>
#include <unordered_map>


namespace apx {

namespace {
// Boost counts precision in decimal digits; round up so that at least `bits` bits are used.
unsigned digits10_for(int bits) { return static_cast<unsigned>(std::ceil(bits * 0.30102999566398120)) + 1; }
}  // namespace

MpfiPrecision::MpfiPrecision(int bits) : saved_digits10_(Mpfi::default_precision()) {
  Mpfi::default_precision(digits10_for(bits));
}
MpfiPrecision::~MpfiPrecision() { Mpfi::default_precision(saved_digits10_); }

int mpfi_working_bits(int bits) {
  return static_cast<int>(boost::multiprecision::detail::digits10_2_2(digits10_for(bits)));
}

Mpfi mpfi_of(const Rational& q) {
  Mpfi r;
  mpfi_set_q(r.backend().data(), q.backend().data());
  return r;
}

Mpfi mpfi_of(const Enclosure& e) {
  auto lo = parse_rational(e.lower), hi = parse_rational(e.upper);
  Mpfi r;
  if (lo && hi) {
    mpfi_interv_q(r.backend().data(), lo->backend().data(), hi->backend().data());
  } else {  // "inf", "nan": an enclosure that says nothing
    mpfr_set_inf(&r.backend().data()->left, -1);
    mpfr_set_inf(&r.backend().data()->right, 1);
  }
  return r;
}

namespace {
struct RationalHash {
  std::size_t operator()(const Rational& q) const { return rational_hash(q); }
};
constexpr std::size_t kLogCacheEntries = 1 << 16;
}  // namespace

Mpfi log_enclosure(const Rational& q, int bits) {
  thread_local std::unordered_map<Rational, Mpfi, RationalHash> cache;
  thread_local int cached_bits = 0;
  const int working = mpfi_working_bits(bits);
  if (cached_bits != working || cache.size() >= kLogCacheEntries) {
    cache.clear();
    cached_bits = working;
  }
  auto it = cache.find(q);
  if (it != cache.end()) return it->second;
  Mpfi x, v;
  mpfi_set_prec(x.backend().data(), static_cast<mpfr_prec_t>(working));
  mpfi_set_prec(v.backend().data(), static_cast<mpfr_prec_t>(working));
  mpfi_set_q(x.backend().data(), q.backend().data());
  v = log_narrow(x);
  cache.emplace(q, v);
  return v;
}

Mpfi log_narrow(const Mpfi& x) {
  mpfi_srcptr xv = x.backend().data();
  Mpfi r;
  mpfi_ptr rv = r.backend().data();
  const mpfr_prec_t prec = mpfi_get_prec(xv);
  mpfi_set_prec(rv, prec);
  mpfr_srcptr lo = &xv->left, hi = &xv->right;
  if (!mpfr_regular_p(lo) || !mpfr_number_p(hi) || mpfr_sgn(lo) <= 0) {
    mpfi_log(rv, xv);
    return r;
  }
  log_bounds_narrow(&rv->left, &rv->right, lo, hi);
  return r;
}

void log_bounds_narrow(mpfr_ptr out_lo, mpfr_ptr out_hi, mpfr_srcptr lo, mpfr_srcptr hi) {
  const mpfr_prec_t prec = mpfr_get_prec(out_lo);
  mpfr_t d;  // (hi - lo) / lo, rounded up (before out_lo is written: lo may be out_lo)
  mpfr_init2(d, prec);
  mpfr_sub(d, hi, lo, MPFR_RNDU);
  mpfr_div(d, d, lo, MPFR_RNDU);
  const bool wide = !mpfr_zero_p(d) && mpfr_get_exp(d) >= -static_cast<mpfr_exp_t>(prec / 2);
  if (wide) mpfr_log(out_hi, hi, MPFR_RNDU);  // before out_lo is written: hi may be out_hi
  const int inexact = mpfr_log(out_lo, lo, MPFR_RNDD);
  if (!wide) {
    mpfr_set(out_hi, out_lo, MPFR_RNDU);       // same precision: exact
    if (inexact != 0) mpfr_nextabove(out_hi);  // log lo lies strictly between l and the next number up
    // the bound's excess over log(hi / lo) is below d^2 / 2: within an ulp while d < 2^(-prec/2)
    if (!mpfr_zero_p(d)) mpfr_add(out_hi, out_hi, d, MPFR_RNDU);
  }
  mpfr_clear(d);
}

int mpfi_default_bits() {
  return static_cast<int>(boost::multiprecision::detail::digits10_2_2(Mpfi::default_precision()));
}

}  // namespace apx

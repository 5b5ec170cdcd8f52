#include "apx/numbers/mpfi.hpp"
#include "apx/numbers/thread_caches.hpp"

#include <cmath>


namespace apx {

MpfrThreadCaches::~MpfrThreadCaches() { mpfr_free_cache2(MPFR_FREE_LOCAL_CACHE); }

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

int mpfi_default_bits() {
  return static_cast<int>(boost::multiprecision::detail::digits10_2_2(Mpfi::default_precision()));
}

}  // namespace apx

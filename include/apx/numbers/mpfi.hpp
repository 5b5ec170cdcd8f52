// MPFI intervals (Boost.Multiprecision) without CGAL: the certified logarithms of exact runs,
// the high-precision interval arithmetic, and the claim checks' certified sides.
//
// Precision is an explicit argument: a computation that creates MPFI numbers holds an
// MpfiPrecision for its run. Boost 1.74 keeps one default precision for the whole process
// (temporaries of + - * / take it), so the scope sets it and puts the previous one back; two
// computations at different precisions must not run at the same time in one process.
#pragma once
#include <mpfi.h>
#include <mpfr.h>

#include <boost/multiprecision/mpfi.hpp>

#include "apx/numbers/enclosure.hpp"
#include "apx/rational.hpp"

namespace apx {

using Mpfi = boost::multiprecision::number<boost::multiprecision::mpfi_float_backend<0>, boost::multiprecision::et_off>;

// The MPFI working precision (at least `bits` bits) for the numbers created while it lives.
class MpfiPrecision {
 public:
  explicit MpfiPrecision(int bits);
  ~MpfiPrecision();
  MpfiPrecision(const MpfiPrecision&) = delete;
  MpfiPrecision& operator=(const MpfiPrecision&) = delete;

 private:
  unsigned saved_digits10_;
};

// Decimal enclosure of [lo, hi] with outward rounding, `digits` significant digits.
Enclosure enclosure_from_mpfr(const mpfr_t lo, const mpfr_t hi, int digits);
// Digits follow the width: three beyond the first digit where lower and upper may differ.
Enclosure enclosure_of(const Mpfi& x);
Mpfi mpfi_of(const Rational& q);
// The interval [lower, upper] of a printed enclosure (its decimals are exact values).
Mpfi mpfi_of(const Enclosure& e);

// The bits MPFI numbers carry under MpfiPrecision(bits) (Boost rounds up through decimal digits).
int mpfi_working_bits(int bits);

// An enclosure of log q (q > 0) at mpfi_working_bits(bits), memoised per thread: posteriors
// repeat across leaves, and an MPFI logarithm costs more than the rest of a leaf.
Mpfi log_enclosure(const Rational& q, int bits);

// An enclosure of log x at x's precision with one correctly rounded logarithm instead of
// mpfi_log's two: for 0 < lo <= hi,
//   log lo in [l, next_above(l)] with l = log(lo) rounded down (exact when MPFR says so), and
//   log hi = log lo + log(hi / lo) <= log lo + (hi - lo) / lo, rounded up.
// The bound exceeds log hi by less than ((hi - lo) / lo)^2 / 2, so it is used while
// (hi - lo) / lo < 2^(-prec/2) (an ulp or so); wider intervals take a second logarithm for hi.
// Where lo <= 0 (or x is not finite) it is mpfi_log's answer.
Mpfi log_narrow(const Mpfi& x);
// The same bound on MPFR endpoints (0 < lo <= hi, hi finite), at out_lo's and out_hi's
// precision (equal): what log_narrow and the double intervals' logarithm (interval.cpp) share.
void log_bounds_narrow(mpfr_ptr out_lo, mpfr_ptr out_hi, mpfr_srcptr lo, mpfr_srcptr hi);

// The bits MPFI numbers created now carry (the current MpfiPrecision's mpfi_working_bits).
int mpfi_default_bits();

}  // namespace apx

// MPFI intervals (Boost.Multiprecision) without CGAL: the high-precision interval arithmetic, and the claim checks' certified sides.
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
#include "apx/numbers/rational.hpp"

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

// The bits MPFI numbers created now carry (the current MpfiPrecision's mpfi_working_bits).
int mpfi_default_bits();

}  // namespace apx

// MPFI intervals (Boost.Multiprecision) without CGAL: for the claim checks' certified sides.
#pragma once
#include <mpfi.h>
#include <mpfr.h>

#include <boost/multiprecision/mpfi.hpp>

#include "apx/enclosure.hpp"
#include "apx/rational.hpp"

namespace apx {

using Mpfi = boost::multiprecision::number<boost::multiprecision::mpfi_float_backend<0>, boost::multiprecision::et_off>;

// Sets the MPFI working precision (bits) for numbers created afterwards. Call before threads start.
void set_mpfi_precision(int bits);
// Decimal enclosure of [lo, hi] with outward rounding, `digits` significant digits.
Enclosure enclosure_from_mpfr(const mpfr_t lo, const mpfr_t hi, int digits);
// [lo, hi] as an enclosure (17 digits, rounded outward).
Enclosure enclosure_of_bounds(double lo, double hi);
Enclosure enclosure_of(const Mpfi& x);
Mpfi mpfi_of(const Rational& q);
// The interval [lower, upper] of a printed enclosure (its decimals are exact values).
Mpfi mpfi_of(const Enclosure& e);
// Enclosures of log q, memoised per thread.
Mpfi log_enclosure_cached(const Rational& q);

}  // namespace apx

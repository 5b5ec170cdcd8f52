// The certified natural logarithm (src/numbers/log.cpp), for MPFI and exact runs; the double
// intervals' one is declared beside DInterval (interval.hpp) and is bounds mode's 53-bit table
// and series (directed.hpp), the same mathematics, in interval arithmetic.
//
// Up to kLogSeriesMaxBits, a bound at precision p takes a table and a short series instead of
// MPFR's logarithm (AGM; ten times the cost at 92 bits). For x > 0,
//   x = 2^E m with m in [1, 2),  c = 1 + k/256 <= m the start of m's table cell (m - c < 2^-8),
//   log x = E log 2 + log c + 2 atanh(u),  u = (m - c) / (m + c) in [0, 2^-9),
//   2 atanh(u) = 2 sum_{j>=0} u^(2j+1) / (2j+1).
// The first n terms are summed, n the least with (2^-9)^(2n+1) <= 2^-(p+4); the rest lies in
// [0, 2 u^(2n+1) / ((2n+1)(1 - u^2))], below u^(2n+1) for n >= 1 and u <= 1/2. log 2, log c
// and 1/(2j+1) are correctly rounded in the bound's direction, and every step (nonnegative
// terms, increasing in u) is rounded that way too: the result is a bound by construction.
// Accuracy is absolute: at most 16 units of 2^-p max(1, |log x|) beyond the correctly rounded
// enclosure (tests/certified/test_log.cpp measures up to 8). Posteriors just below 1 (log x
// tiny) get an absolute, not a relative, error, which is what sums of P log P need.
// Above kLogSeriesMaxBits it is MPFR's correctly rounded logarithm.
#pragma once
#include "apx/numbers/mpfi.hpp"

namespace apx {

constexpr long kLogSeriesMaxBits = 256;

// A bound of log x (x > 0 finite) at out's precision: below log x, or above it when `upper`.
// x's precision must not exceed out's (else MPFR's logarithm is used).
void log_bound(mpfr_ptr out, mpfr_srcptr x, bool upper);

// An enclosure of log x at x's precision: log_bound at each end. Where lo <= 0 or x is not
// finite, mpfi_log's answer (unbounded below, or NaN).
Mpfi log_enclosure(const Mpfi& x);
// The same into out, whose precision becomes x's (no allocation where out already has it).
void log_into(Mpfi& out, const Mpfi& x);

// An enclosure of log q (q > 0) at mpfi_working_bits(bits), memoised per thread: posteriors
// repeat across leaves of exact runs.
Mpfi log_enclosure(const Rational& q, int bits);

}  // namespace apx

// Directed rounding in doubles: the bounds passes' arithmetic (src/engine/bounds/).
// One pass holds a RoundingScope for its direction, so every + - * / of that thread rounds that
// way; constants are rounded the same way from their exact rationals, and the logarithm is
// bounded by a table and a series whose every operation rounds with the FPU (no libm call is
// trusted). Compile the users with -frounding-math (the apxcertified target).
#pragma once
#include <mpfr.h>

#include <cfenv>
#include <cmath>
#include <utility>

#include "apx/numbers/rational.hpp"

namespace apx {

enum class Dir { Down, Up, Nearest };

// Sets the FPU's rounding mode for this thread to `d`, and puts the previous one back.
class RoundingScope {
 public:
  explicit RoundingScope(Dir d) : saved_(std::fegetround()) {
    std::fesetround(d == Dir::Down ? FE_DOWNWARD : d == Dir::Up ? FE_UPWARD : FE_TONEAREST);
  }
  ~RoundingScope() { std::fesetround(saved_); }
  RoundingScope(const RoundingScope&) = delete;
  RoundingScope& operator=(const RoundingScope&) = delete;

 private:
  int saved_;
};

inline mpfr_rnd_t mpfr_rounding(Dir d) { return d == Dir::Down ? MPFR_RNDD : d == Dir::Up ? MPFR_RNDU : MPFR_RNDN; }

// q rounded to a double in direction d.
double round_rational(const Rational& q, Dir d);

// log(1 + k/256) for k < 256, log 2 and 1/log 2, each rounded down and up (by MPFR, once).
struct LogTable {
  double lo[256], hi[256];
  double ln2_lo, ln2_hi, inv_ln2_lo, inv_ln2_hi;
};
const LogTable& log_table();

// A bound on log x for finite x > 0: a lower bound when the FPU rounds down and D == Down, an
// upper bound when it rounds up and D == Up. With x = 2^e m, m in [1, 2), c = 1 + k/256 <= m:
//   log x = e log 2 + log c + 2 atanh(z),  z = (m - c) / (m + c) in [0, 2^-9),
//   2 atanh(z) = 2 (z + z^3/3 + z^5/5 + r),  0 <= r <= z^7 / (7 (1 - z^2)) < z^7.
// m - c is exact (Sterbenz); m + c is rounded against D (so z rounds with D); all terms are
// nonnegative, so rounding each operation with D bounds the sum in direction D.
template <Dir D>
inline double log_bound(double x, const LogTable& t) {
  if constexpr (D == Dir::Nearest) return std::log(x);
  int e = 0;
  double m = std::frexp(x, &e) * 2.0;  // exact
  e -= 1;
  const int k = static_cast<int>((m - 1.0) * 256.0);  // exact
  const double c = 1.0 + k / 256.0;                   // exact
  const double d = m - c;                              // exact
  const double den = -(-m - c);                        // m + c, rounded against D
  const double z = d / den;
  const double z2 = z * z;
  double s = z + z * z2 / 3.0 + z * z2 * z2 / 5.0;
  if constexpr (D == Dir::Up) s += z * z2 * z2 * z2;
  const double ln2 = ((D == Dir::Down) == (e >= 0)) ? t.ln2_lo : t.ln2_hi;
  return static_cast<double>(e) * ln2 + (D == Dir::Down ? t.lo[k] : t.hi[k]) + 2.0 * s;
}

// The same direction's bound on log(1/x) = -log x: the reciprocal rounds with D, and log is
// increasing. Below 2^-1000 the reciprocal could overflow; there log(1/x) lies in [693, 745.2].
template <Dir D>
inline double log_reciprocal_bound(double x, const LogTable& t) {
  if constexpr (D == Dir::Nearest) return -std::log(x);
  if (x < 0x1p-1000) return D == Dir::Down ? 693.0 : 745.2;
  return log_bound<D>(1.0 / x, t);
}

// {lo, hi} with lo <= log x <= hi for finite x > 0: log_bound in each direction, each under
// its own RoundingScope.
std::pair<double, double> directed_log(double x);

}  // namespace apx

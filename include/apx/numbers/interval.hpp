// Double intervals (CGAL's Interval_nt<false>): the operations assume the rounding mode is
// upward and do not set it, so that it is set once per thread instead of twice per operation
// (what Interval_nt<true> does). Every thread computing with DInterval holds a
// DInterval::Protector (IntervalArith::ThreadScope) meanwhile; the engine's interval runs do so
// on the calling thread and on each worker.
// Heavy (CGAL): include only from the certified translation units (the apxcertified target,
// compiled with -frounding-math).
#pragma once
#include <CGAL/Interval_nt.h>

#include <algorithm>

#include "apx/numbers/log.hpp"
#include "apx/numbers/arith.hpp"
#include "apx/numbers/traits.hpp"

namespace apx {

using DInterval = CGAL::Interval_nt<false>;

Enclosure enclosure_of(const DInterval& x);

// Outward conversions.
DInterval dinterval_of(const Rational& q);
DInterval dinterval_of(const Mpfi& x);

// An enclosure of log x (the whole line when x may be <= 0): directed.hpp's table and
// three-term series (log.hpp has the mathematics) in DInterval arithmetic, src/numbers/log.cpp. Called without the
// rounding mode set upward (outside the engine's threads), it sets it for the call.
DInterval log_enclosure(const DInterval& x);

// The double intervals as numbers (traits.hpp lists the operations).
template <>
struct NumberTraits<DInterval> {
  using Log = DInterval;
  static constexpr bool is_interval = true;
  static constexpr int fixed_bits = 53;
  static DInterval from_mpfi(const Mpfi& x) { return dinterval_of(x); }
  static Enclosure enclose(const DInterval& x) { return enclosure_of(x); }
  static DInterval from_rational(const Rational& q) { return dinterval_of(q); }
  static bool is_zero(const DInterval& x) { return x.inf() == 0 && x.sup() == 0; }
  static double upper(const DInterval& x) { return x.sup(); }
  static DInterval widened(const DInterval& x, double lo, double hi) { return x + DInterval(lo, hi); }
  static std::size_t bytes(const DInterval&) { return sizeof(DInterval); }
  static bool overlap(const DInterval& a, const DInterval& b) { return !(a.sup() < b.inf() || b.sup() < a.inf()); }
  static void hull_into(DInterval& a, const DInterval& b) {
    a = DInterval(std::min(a.inf(), b.inf()), std::max(a.sup(), b.sup()));
  }
  static DInterval midpoint(const DInterval& a) { return DInterval(0.5 * a.inf() + 0.5 * a.sup()); }
  static DInterval log(const DInterval& x, int /*bits: always 53*/) { return log_enclosure(x); }
  static void fma_into(DInterval& acc, const DInterval& a, const DInterval& b) { acc += a * b; }
};

// Certified double intervals as an arithmetic (arith.hpp has the others, without CGAL).
struct IntervalArith : ArithOf<DInterval, Arithmetic::Interval> {
  static R to_r(const P& p) { return p; }
  using ThreadScope = DInterval::Protector;  // rounding upward while it lives, then as before
};

}  // namespace apx

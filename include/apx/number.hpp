// The arithmetic as a type. Each *Arith names two number types and the few operations the
// engine needs beyond + - * /:
//   P  carries probabilities, forward weights and their derivatives;
//   R  carries everything that involves a logarithm.
// Heavy (MPFI, CGAL); include only from the translation units that instantiate algorithms.
#pragma once
#include <CGAL/Interval_nt.h>

#include <cmath>
#include <string>

#include "apx/enclosure.hpp"
#include "apx/mpfi.hpp"
#include "apx/rational.hpp"

namespace apx {

using DInterval = CGAL::Interval_nt<true>;  // protected: sets the rounding mode per operation

Enclosure enclosure_of(const DInterval& x);
Enclosure enclosure_of(double x);  // uncertified: lower == upper

// Outward conversions.
DInterval dinterval_of(const Rational& q);
DInterval dinterval_of(const Mpfi& x);
DInterval log_enclosure(const DInterval& x);  // endpoints by MPFR with directed rounding

// Memoised log enclosures: posteriors repeat across leaves, and an MPFI logarithm costs more
// than the rest of a leaf (the Rational overload is in mpfi.hpp).
DInterval log_enclosure_cached(const DInterval& x);

struct ExactArith {
  using P = Rational;
  using R = Mpfi;
  static constexpr Arithmetic kind = Arithmetic::Exact;
  static P from_q(const Rational& q) { return q; }
  static R to_r(const P& p) { return mpfi_of(p); }
  static R log(const P& p) { return log_enclosure_cached(p); }
  static bool is_zero(const P& p) { return mpq_sgn(p.backend().data()) == 0; }
  static R ln2() { return boost::multiprecision::log(Mpfi(2)); }
  static Enclosure enclose(const R& r) { return enclosure_of(r); }
};

struct MpfiArith {
  using P = Mpfi;
  using R = Mpfi;
  static constexpr Arithmetic kind = Arithmetic::Interval;
  static P from_q(const Rational& q) { return mpfi_of(q); }
  static R to_r(const P& p) { return p; }
  static R log(const P& p) { return boost::multiprecision::log(p); }
  static bool is_zero(const P& p) { return mpfi_is_zero(p.backend().data()) > 0; }
  static R ln2() { return boost::multiprecision::log(Mpfi(2)); }
  static Enclosure enclose(const R& r) { return enclosure_of(r); }
};

struct IntervalArith {
  using P = DInterval;
  using R = DInterval;
  static constexpr Arithmetic kind = Arithmetic::Interval;
  static P from_q(const Rational& q) { return dinterval_of(q); }
  static R to_r(const P& p) { return p; }
  static R log(const P& p) { return log_enclosure_cached(p); }
  static bool is_zero(const P& p) { return p.inf() == 0 && p.sup() == 0; }
  static R ln2() { return log_enclosure(DInterval(2)); }
  static Enclosure enclose(const R& r) { return enclosure_of(r); }
};

struct DoubleArith {
  using P = double;
  using R = double;
  static constexpr Arithmetic kind = Arithmetic::Double;
  static P from_q(const Rational& q) { return q.convert_to<double>(); }
  static R to_r(const P& p) { return p; }
  static R log(const P& p) { return std::log(p); }
  static bool is_zero(const P& p) { return p == 0; }
  static R ln2() { return std::log(2.0); }
  static Enclosure enclose(const R& r) { return enclosure_of(r); }
};

}  // namespace apx

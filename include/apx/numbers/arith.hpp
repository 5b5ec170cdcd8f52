// The arithmetics of the enumeration, as types. Each names two number types and how they meet:
//   P  carries probabilities, forward weights and their derivatives;
//   R  carries everything that involves a logarithm (NumberTraits<P>::Log).
// The engine is written once over an arithmetic and instantiated for each (src/engine/run_*.cpp).
// Heavy (MPFI, CGAL): include only from the certified translation units.
#pragma once
#include "apx/numbers/interval.hpp"
#include "apx/numbers/traits.hpp"

namespace apx {

template <class PType, Arithmetic Kind>
struct ArithOf {
  using P = PType;
  using R = typename NumberTraits<P>::Log;
  using PT = NumberTraits<P>;
  static constexpr Arithmetic kind = Kind;
  static P from_q(const Rational& q) { return PT::from_rational(q); }
  static bool is_zero(const P& p) { return PT::is_zero(p); }
  static R log(const P& p, int bits) { return PT::log(p, bits); }
  static R ln2(int bits) { return NumberTraits<R>::log(R(2), bits); }
  static Enclosure enclose(const R& r) { return enclosure_of(r); }
};

// Rational probabilities and derivatives; logarithms enclosed by MPFI.
struct ExactArith : ArithOf<Rational, Arithmetic::Exact> {
  static R to_r(const P& p) { return mpfi_of(p); }
};
// Certified intervals above 53 bits.
struct MpfiArith : ArithOf<Mpfi, Arithmetic::Interval> {
  static R to_r(const P& p) { return p; }
};
// Certified double intervals.
struct IntervalArith : ArithOf<DInterval, Arithmetic::Interval> {
  static R to_r(const P& p) { return p; }
};
// Plain doubles: fast, uncertified.
struct DoubleArith : ArithOf<double, Arithmetic::Double> {
  static R to_r(const P& p) { return p; }
};

}  // namespace apx

// The arithmetics of the enumeration, as types. Each names two number types and how they meet:
//   P  carries probabilities, forward weights and their derivatives;
//   R  carries everything that involves a logarithm (NumberTraits<P>::Log).
// The engine is written once over an arithmetic and instantiated for each (src/engine/run_*.cpp).
// The arithmetic-level operations: conversions (from_q, to_r), log, ln2, enclose and add_mul.
// IntervalArith (double intervals) is in interval.hpp, the one CGAL header; these need MPFI only.
#pragma once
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
  static void log_into(R& out, const P& p, int bits) { out = PT::log(p, bits); }  // out = log(p, bits)
  static R ln2(int bits) { return NumberTraits<R>::log(R(2), bits); }
  static Enclosure enclose(const R& r) { return NumberTraits<R>::enclose(r); }
  static void add_mul(R& acc, const P& p, const R& r) { acc += p * r; }  // acc += p * r
  // What each thread running the arithmetic holds while it computes (IntervalArith: the
  // rounding mode its operations assume); nothing for the others.
  struct ThreadScope {};
};

// Rational probabilities and derivatives; logarithms enclosed by MPFI.
struct ExactArith : ArithOf<Rational, Arithmetic::Exact> {
  static R to_r(const P& p) { return mpfi_of(p); }
  // without a temporary (an MPFI temporary costs an allocation per term)
  static void add_mul(R& acc, const P& p, const R& r) {
    thread_local Mpfi tmp;
    mpfi_ptr t = tmp.backend().data();
    mpfi_srcptr a = acc.backend().data();
    if (mpfi_get_prec(t) != mpfi_get_prec(a)) mpfi_set_prec(t, mpfi_get_prec(a));
    mpfi_mul_q(t, r.backend().data(), p.backend().data());
    mpfi_add(acc.backend().data(), a, t);
  }
};
// Certified intervals above 53 bits.
struct MpfiArith : ArithOf<Mpfi, Arithmetic::Interval> {
  static R to_r(const P& p) { return p; }
  static void log_into(R& out, const P& p, int /*bits: p's own*/) { apx::log_into(out, p); }  // no allocation
  static void add_mul(R& acc, const P& p, const R& r) { NumberTraits<Mpfi>::fma_into(acc, p, r); }
};
// Plain doubles: fast, uncertified.
struct DoubleArith : ArithOf<double, Arithmetic::Double> {
  static R to_r(const P& p) { return p; }
};

}  // namespace apx

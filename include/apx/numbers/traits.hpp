// The one customisation point of the number types (as Eigen's NumTraits<T>): everything the
// algorithms need of a number beyond + - * /, for Rational (exact), Mpfi (MPFI intervals),
// DInterval (double intervals), double (uncertified) and Zp (fingerprints mod p).
//
//   from_rational(q)   q converted (outward for intervals, to nearest for double); from_mpfi alike
//   enclose(x)         the printed enclosure (log types: Mpfi, DInterval, double)
//   is_interval        whether values are enclosures (merging then goes through filtered.hpp)
//   fixed_bits         the precision the type always has (53 for doubles), 0 when the run sets it
//   is_zero(x)         x is certainly 0 (an interval: [0, 0])
//   upper(x)           a double >= x (an interval: >= its upper end); lower for intervals
//   widened(x, lo, hi) an enclosure of x + [lo, hi] (lo <= 0 <= hi); double: x (uncertified)
//   bytes(x)           the heap bytes x holds, approximately (memory guards)
//   hash(x)            a hash of x's value (merge keys); equal values hash alike
//   overlap, hull_into, midpoint (intervals): the filter's and the hull merge's operations
//   log(x, bits)       an enclosure of log x in the log type, at `bits` bits where that applies
//   fma_into(acc,a,b)  acc += a * b without a heap temporary where the type has one
// The double intervals' specialisation is in interval.hpp (CGAL); this header needs MPFI only.
#pragma once
#include <cmath>
#include <cstddef>
#include <algorithm>
#include <functional>

#include "apx/common/hash.hpp"
#include "apx/numbers/modp.hpp"
#include "apx/numbers/log.hpp"

namespace apx {

template <class T>
struct NumberTraits;

template <>
struct NumberTraits<Rational> {
  using Log = Mpfi;
  static constexpr bool is_interval = false;
  static constexpr int fixed_bits = 0;  // exact
  static Rational from_rational(const Rational& q) { return q; }
  static bool is_zero(const Rational& x) { return mpq_sgn(x.backend().data()) == 0; }
  static double upper(const Rational& x) { return std::nextafter(x.convert_to<double>(), INFINITY); }
  static std::size_t bytes(const Rational& q) {
    const auto* r = q.backend().data();
    return sizeof(Rational) + 8 * (mpz_size(mpq_numref(r)) + mpz_size(mpq_denref(r)) + 2);
  }
  static std::size_t hash(const Rational& q) { return rational_hash(q); }
  static bool same_key(const Rational& a, const Rational& b) { return a == b; }
  static Mpfi log(const Rational& q, int bits) { return log_enclosure(q, bits); }
  static void fma_into(Rational& acc, const Rational& a, const Rational& b) {
    thread_local Rational tmp;  // the hot loops' main cost was malloc
    if (mpq_sgn(a.backend().data()) == 0 || mpq_sgn(b.backend().data()) == 0) return;
    mpq_mul(tmp.backend().data(), a.backend().data(), b.backend().data());
    mpq_add(acc.backend().data(), acc.backend().data(), tmp.backend().data());
  }
};

template <>
struct NumberTraits<Mpfi> {
  using Log = Mpfi;
  static constexpr bool is_interval = true;
  static constexpr int fixed_bits = 0;  // the run's precision
  static Mpfi from_mpfi(const Mpfi& x) { return x; }
  static Enclosure enclose(const Mpfi& x) { return enclosure_of(x); }
  static Mpfi from_rational(const Rational& q) { return mpfi_of(q); }
  static bool is_zero(const Mpfi& x) { return mpfi_is_zero(x.backend().data()) > 0; }
  static double lower(const Mpfi& x) { return mpfr_get_d(&x.backend().data()->left, MPFR_RNDD); }
  static double upper(const Mpfi& x) { return mpfr_get_d(&x.backend().data()->right, MPFR_RNDU); }
  static Mpfi widened(const Mpfi& x, double lo, double hi) {
    Mpfi r = x;
    mpfr_add_d(&r.backend().data()->left, &x.backend().data()->left, lo, MPFR_RNDD);
    mpfr_add_d(&r.backend().data()->right, &x.backend().data()->right, hi, MPFR_RNDU);
    return r;
  }
  static std::size_t bytes(const Mpfi& x) { return sizeof(Mpfi) + 2 * 8 * ((mpfi_get_prec(x.backend().data()) + 63) / 64); }
  static bool overlap(const Mpfi& a, const Mpfi& b) {
    return mpfr_cmp(&a.backend().data()->right, &b.backend().data()->left) >= 0 &&
           mpfr_cmp(&b.backend().data()->right, &a.backend().data()->left) >= 0;
  }
  static void hull_into(Mpfi& a, const Mpfi& b) { mpfi_union(a.backend().data(), a.backend().data(), b.backend().data()); }
  static Mpfi midpoint(const Mpfi& a) {
    Mpfi r = a;
    mpfi_mid(&r.backend().data()->left, a.backend().data());
    mpfr_set(&r.backend().data()->right, &r.backend().data()->left, MPFR_RNDN);
    return r;
  }
  // at x's own precision (the run's), so `bits` is what x already carries
  static Mpfi log(const Mpfi& x, int /*bits*/) { return log_enclosure(x); }
  // through a per-thread scratch at acc's precision: a temporary costs two allocations
  static void fma_into(Mpfi& acc, const Mpfi& a, const Mpfi& b) {
    thread_local Mpfi tmp;
    mpfi_ptr t = tmp.backend().data(), s = acc.backend().data();
    if (mpfi_get_prec(t) != mpfi_get_prec(s)) mpfi_set_prec(t, mpfi_get_prec(s));
    mpfi_mul(t, a.backend().data(), b.backend().data());
    mpfi_add(s, s, t);
  }
};

template <>
struct NumberTraits<double> {
  using Log = double;
  static constexpr bool is_interval = false;
  static constexpr int fixed_bits = 53;
  static double from_mpfi(const Mpfi& x) { return x.convert_to<double>(); }
  static Enclosure enclose(double x) { return enclosure_of(x); }
  static double from_rational(const Rational& q) { return q.convert_to<double>(); }
  static bool is_zero(double x) { return x == 0; }
  static double upper(double x) { return x; }
  static double widened(double x, double, double) { return x; }
  static std::size_t bytes(double) { return sizeof(double); }
  // Uncertified merging: values that agree on a 2^-36 grid share a key, and 0 keys apart from
  // every nonzero value (a tiny entry is not zero: its children differ, and so would the
  // sequence count).
  static double key(double x) { return x == 0 ? -1.0 : std::nearbyint(std::ldexp(x, 36)); }
  static std::size_t hash(double x) { return std::hash<double>()(key(x)); }
  static bool same_key(double a, double b) { return key(a) == key(b); }
  static double log(double x, int /*bits*/) { return std::log(x); }
  static void fma_into(double& acc, double a, double b) { acc += a * b; }
};

// Fingerprints need only these three (merged mode's filter keys).
template <>
struct NumberTraits<Zp> {
  static constexpr bool is_interval = false;
  static Zp from_rational(const Rational& q) { return Zp::of(q).value_or(Zp{0}); }
  static bool is_zero(const Zp& x) { return x.v == 0; }
  static void fma_into(Zp& acc, const Zp& a, const Zp& b) { acc += a * b; }
};

}  // namespace apx

// The number types' one customisation point (numbers/traits.hpp) and the arithmetics
// (numbers/arith.hpp), tested typed over every type: each operation's contract, then the
// engine's H and gradient in each arithmetic against the exact one. Compiled with CGAL's
// rounding flag (the tests' certified target), like the code it tests.
#include <catch2/catch.hpp>

#include <cmath>

#include "apx/numbers/arith.hpp"
#include "apx/numbers/interval.hpp"
#include "apx/numbers/filtered.hpp"
#include "../helpers.hpp"

using namespace apx;
using namespace apx::test;

namespace {
// [lo, hi] of a number as exact rationals (a double converts exactly).
template <class T>
std::pair<Rational, Rational> bounds_of(const T& x) {
  if constexpr (std::is_same_v<T, Rational>) {
    return {x, x};
  } else if constexpr (std::is_same_v<T, double>) {
    return {Rational(x), Rational(x)};
  } else if constexpr (std::is_same_v<T, DInterval>) {
    return {Rational(x.inf()), Rational(x.sup())};
  } else {
    Rational lo, hi;
    mpfr_get_q(lo.backend().data(), &x.backend().data()->left);
    mpfr_get_q(hi.backend().data(), &x.backend().data()->right);
    return {lo, hi};
  }
}
template <class T>
constexpr bool kCertified = !std::is_same_v<T, double>;
// DInterval's operations need the rounding mode upward (interval.hpp): its Protector.
struct NoScope {};
template <class T>
using RoundingFor = std::conditional_t<std::is_same_v<T, DInterval>, DInterval::Protector, NoScope>;
}  // namespace

TEMPLATE_TEST_CASE("NumberTraits: conversion, zero test, upper bound, widening, bytes and hash", "[numbers]", Rational, Mpfi,
                   DInterval, double) {
  const RoundingFor<TestType> rounding;
  using NT = NumberTraits<TestType>;
  const MpfiPrecision precision(128);
  const Rational third(1, 3);
  const TestType x = NT::from_rational(third);
  const auto [lo, hi] = bounds_of(x);
  if constexpr (kCertified<TestType>) {
    CHECK(lo <= third);  // outward
    CHECK(third <= hi);
  } else {
    CHECK(Rational(std::fabs((lo - third).template convert_to<double>())) < Rational(1, 1000000000000000ll));
  }
  if constexpr (std::is_same_v<TestType, Rational>) CHECK(x == third);  // exact means exact
  CHECK(NT::is_zero(NT::from_rational(Rational(0))));
  CHECK_FALSE(NT::is_zero(x));
  CHECK_FALSE(NT::is_zero(NT::from_rational(Rational(1, 1000000))));
  if constexpr (kCertified<TestType>) CHECK(Rational(NT::upper(x)) >= third);
  CHECK(NT::bytes(x) >= sizeof(TestType));
  if constexpr (!std::is_same_v<TestType, Rational>) {
    const TestType w = NT::widened(x, -1e-3, 2e-3);
    const auto [wlo, whi] = bounds_of(w);
    if constexpr (kCertified<TestType>) {
      CHECK(wlo <= third - Rational(1, 1000));
      CHECK(whi >= third + Rational(2, 1000));
    } else {
      CHECK(w == x);  // uncertified: nothing to widen
    }
  }
  if constexpr (std::is_same_v<TestType, Rational> || std::is_same_v<TestType, double>) {
    CHECK(NT::hash(NT::from_rational(Rational(2, 6))) == NT::hash(x));  // equal values hash alike
    CHECK(NT::same_key(NT::from_rational(Rational(2, 6)), x));
    CHECK_FALSE(NT::same_key(NT::from_rational(Rational(1, 2)), x));
  }
}

TEMPLATE_TEST_CASE("NumberTraits: the log enclosure at an explicit precision, and the interval operations", "[numbers]",
                   Rational, Mpfi, DInterval, double) {
  const RoundingFor<TestType> rounding;
  using NT = NumberTraits<TestType>;
  using Log = typename NT::Log;
  const MpfiPrecision precision(128);
  // log(2/7) to 300 bits, as the reference
  Mpfi ref;
  mpfi_set_prec(ref.backend().data(), 300);
  mpfi_set_q(ref.backend().data(), Rational(2, 7).backend().data());
  mpfi_log(ref.backend().data(), ref.backend().data());
  Rational mid;
  {
    mpfr_t m;
    mpfr_init2(m, 300);
    mpfi_mid(m, ref.backend().data());
    mpfr_get_q(mid.backend().data(), m);
    mpfr_clear(m);
  }
  const Log l = NT::log(NT::from_rational(Rational(2, 7)), 128);
  const auto [lo, hi] = bounds_of(l);
  if constexpr (kCertified<TestType>) {
    CHECK(lo <= mid);
    CHECK(mid <= hi);
    const double width = (hi - lo).template convert_to<double>();
    CHECK(width < (std::is_same_v<TestType, DInterval> ? 1e-15 : 1e-35));  // the precision asked for
  } else {
    CHECK(std::fabs((lo - mid).template convert_to<double>()) < 1e-15);
  }
  if constexpr (std::is_same_v<TestType, Mpfi> || std::is_same_v<TestType, DInterval>) {
    TestType a = NT::from_rational(Rational(1, 3)), b = NT::from_rational(Rational(1, 2));
    CHECK_FALSE(NT::overlap(a, b));
    CHECK(intervals_equal(std::vector<TestType>{a}, std::vector<TestType>{b}) == Uncertain::False);
    CHECK(intervals_equal(std::vector<TestType>{a}, std::vector<TestType>{a}) == Uncertain::Unknown);  // overlap proves nothing
    NT::hull_into(a, b);
    const auto [hlo, hhi] = bounds_of(a);
    CHECK(hlo <= Rational(1, 3));
    CHECK(hhi >= Rational(1, 2));
    CHECK(NT::overlap(a, b));
    const auto [mlo, mhi] = bounds_of(NT::midpoint(a));
    CHECK(mlo == mhi);
    CHECK(mlo > Rational(1, 3));
    CHECK(mlo < Rational(1, 2));
  }
}

TEST_CASE("DInterval encloses only under its Protector (the rounding mode its operations assume)", "[numbers]") {
  const double third = 1.0 / 3.0;  // round to nearest: not 1/3
  {
    const DInterval::Protector upward;
    const DInterval x = DInterval(1) / DInterval(3);
    CHECK(x.inf() < x.sup());  // a true enclosure of 1/3
    CHECK(Rational(x.inf()) < Rational(1, 3));
    CHECK(Rational(1, 3) < Rational(x.sup()));
  }
  // to nearest, without the Protector: both ends round to the same double, which is not 1/3
  volatile double one = 1, three = 3;  // computed at run time, in the current rounding mode
  const DInterval y = DInterval(one) / DInterval(three);
  CHECK(y.inf() == third);
  CHECK(y.sup() == third);
}

TEST_CASE("filtered_equal: fingerprints, then intervals, then the exact test only where they cannot decide", "[numbers]") {
  const std::vector<DInterval> a{DInterval(0.25, 0.5)}, b{DInterval(0.75, 1.0)}, c{DInterval(0.4, 0.8)};
  FilterStage stage = FilterStage::Exact;
  int calls = 0;
  auto exact_true = [&] { ++calls; return true; };
  CHECK_FALSE(filtered_equal(false, a, c, exact_true, stage));  // fingerprints disagree
  CHECK(stage == FilterStage::Fingerprint);
  CHECK_FALSE(filtered_equal(true, a, b, exact_true, stage));  // disjoint intervals
  CHECK(stage == FilterStage::Interval);
  CHECK(calls == 0);
  CHECK(filtered_equal(true, a, c, exact_true, stage));  // overlap: the exact test decides
  CHECK(stage == FilterStage::Exact);
  CHECK_FALSE(filtered_equal(true, a, c, [&] { ++calls; return false; }, stage));
  CHECK(calls == 2);
}

namespace {
// The arithmetic's EngineOptions, and whether its enclosures are certified.
template <class A>
EngineOptions options_for(int horizon, Mode mode) {
  EngineOptions o = options(horizon, A::kind, mode);
  o.precision_bits = std::is_same_v<A, MpfiArith> ? 160 : std::is_same_v<A, IntervalArith> ? 53 : 128;
  return o;
}
}  // namespace

TEMPLATE_TEST_CASE("each arithmetic, tree and merged: H and the gradient against exact arithmetic", "[numbers]", ExactArith,
                   MpfiArith, IntervalArith, DoubleArith) {
  const Model m = load_model(model_path("memory2.json"));
  const Policy p = load_policy(model_path("memory2-policy.json"), m);
  const EngineResult exact = evaluate(m, p, options(4, Arithmetic::Exact, Mode::Tree));
  for (Mode mode : {Mode::Tree, Mode::Merged}) {
    const EngineResult r = evaluate(m, p, options_for<TestType>(4, mode));
    INFO("mode " << r.mode << ", arithmetic " << r.arithmetic << ", " << r.precision_bits << " bits");
    CHECK(r.arithmetic == arithmetic_name(TestType::kind));
    CHECK(r.precision_bits == (std::is_same_v<TestType, MpfiArith> ? 160 : std::is_same_v<TestType, ExactArith> ? 128 : 53));
    CHECK(r.sequences == exact.sequences);
    REQUIRE(r.gradient.size() == exact.gradient.size());
    if constexpr (TestType::kind == Arithmetic::Double) {
      CHECK(std::fabs(r.entropy.lo - exact.entropy.lo) < 1e-12);
      for (std::size_t i = 0; i < r.gradient.size(); ++i) CHECK(std::fabs(r.gradient[i].lo - exact.gradient[i].lo) < 1e-12);
    } else {
      CHECK(overlaps(r.entropy, exact.entropy));  // both hold the true value
      CHECK(r.entropy.width() < (std::is_same_v<TestType, IntervalArith> ? 1e-12 : 1e-30));
      for (std::size_t i = 0; i < r.gradient.size(); ++i) CHECK(overlaps(r.gradient[i], exact.gradient[i]));
    }
  }
}

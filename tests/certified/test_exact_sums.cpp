// src/engine/bounds/exact_sums.hpp: exact, order-free sums of long doubles, rounded once in the FPU's
// direction; packed and unpacked without loss.
#include <catch2/catch.hpp>
#include <mpfr.h>

#include <algorithm>
#include <cfenv>
#include <random>
#include <vector>

#include "../../src/engine/bounds/exact_sums.hpp"

namespace {
using apx::engine::ExactSums;

// The terms' sum in MPFR at 4000 bits (exact for these), rounded to a double with rnd.
double reference(const std::vector<long double>& terms, mpfr_rnd_t rnd) {
  mpfr_t s, x;
  mpfr_init2(s, 4000);
  mpfr_init2(x, 64);
  mpfr_set_ui(s, 0, MPFR_RNDN);
  for (long double t : terms) {
    mpfr_set_ld(x, t, MPFR_RNDN);
    mpfr_add(s, s, x, MPFR_RNDN);
  }
  const double d = mpfr_get_d(s, rnd);
  mpfr_clear(s);
  mpfr_clear(x);
  return d;
}

double rounded_with(const ExactSums& e, int mode) {
  const int saved = std::fegetround();
  std::fesetround(mode);
  const double d = e.rounded()[0];
  std::fesetround(saved);
  return d;
}
}  // namespace

TEST_CASE("ExactSums: any order of the terms gives the same sum, the correctly rounded one in each direction", "[numbers]") {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> mant(0.5, 1.0);
  std::uniform_int_distribution<int> exp(-1070, 60);
  std::vector<long double> terms;
  for (int i = 0; i < 300; ++i) {
    const long double t = std::ldexp(static_cast<long double>(mant(rng)), exp(rng)) * (i % 7 == 0 ? -1 : 1);
    terms.push_back(t);
  }
  terms.push_back(std::ldexp(1.0L, -1074));  // the least double
  ExactSums a;
  a.resize(1);
  for (long double t : terms) a.add(0, t);
  std::shuffle(terms.begin(), terms.end(), rng);
  ExactSums b, c;
  b.resize(1);
  c.resize(1);
  for (std::size_t i = 0; i < terms.size(); ++i) (i % 2 ? b : c).add(0, terms[i]);
  b.add(c);
  for (int mode : {FE_DOWNWARD, FE_UPWARD, FE_TONEAREST}) {
    const mpfr_rnd_t rnd = mode == FE_DOWNWARD ? MPFR_RNDD : mode == FE_UPWARD ? MPFR_RNDU : MPFR_RNDN;
    CHECK(rounded_with(a, mode) == reference(terms, rnd));
    CHECK(rounded_with(b, mode) == rounded_with(a, mode));
  }
  // a naive long double sum in two orders generally differs; the exact one does not
  CHECK(rounded_with(a, FE_DOWNWARD) < rounded_with(a, FE_UPWARD));
}

TEST_CASE("ExactSums: packed and unpacked without loss; words that do not hold the sums are refused", "[numbers]") {
  ExactSums a;
  a.resize(3);
  a.add(0, 1.5L);
  a.add(0, std::ldexp(1.0L, -1000));
  a.add(2, -std::ldexp(3.0L, 70));
  ExactSums b;
  REQUIRE(b.unpack(a.packed(), 3));
  CHECK(b.packed() == a.packed());
  CHECK(b.rounded() == a.rounded());
  std::vector<std::uint64_t> words = a.packed();
  words.pop_back();
  CHECK_FALSE(b.unpack(words, 3));
  CHECK_FALSE(b.unpack(a.packed(), 2));
  CHECK_THROWS_AS(a.add(1, std::ldexp(1.0L, -1200)), std::logic_error);
}

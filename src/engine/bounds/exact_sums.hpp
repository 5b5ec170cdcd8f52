// Exact sums of long doubles: each sum an integer count of 2^-kScale (GMP), so that adding is
// exact, the order of the terms does not matter, and one rounding at the end, in the caller's
// direction, gives the same double for every split of the terms (over threads, over MPI ranks,
// over the blocks of BlockSums). kScale covers every long double made by adding doubles: such
// a sum is a multiple of 2^-1074 (the least double's step), and 2^-64 more allows any 64-bit
// significand at that exponent; a term finer than that is refused (std::logic_error).
// Internal to src/engine/ (bounds mode's sums).
#pragma once
#include <gmp.h>
#include <mpfr.h>

#include <algorithm>
#include <cfenv>
#include <cfloat>
#include <cmath>
#include <cstring>
#include <cstdint>
#include <stdexcept>
#include <vector>

#include <boost/multiprecision/gmp.hpp>

namespace apx::engine {

class ExactSums {
  static_assert(LDBL_MANT_DIG == 64, "exact sums: the x87 80-bit long double");

 public:
  static constexpr int kScale = 1138;
  using Integer = boost::multiprecision::mpz_int;

  void resize(std::size_t n) { sums_.assign(n, Integer(0)); }
  std::size_t size() const { return sums_.size(); }

  void add(std::size_t i, long double x) {
    if (x == 0) return;
    // x87 extended: a 64-bit significand m (explicit leading bit) and a 15-bit biased exponent,
    // x = m 2^(exponent - 16383 - 63) (exponent 0: subnormal, as if 1)
    unsigned char bytes[sizeof(long double)];
    std::memcpy(bytes, &x, sizeof x);
    std::uint64_t m = 0;
    std::uint16_t top = 0;
    std::memcpy(&m, bytes, sizeof m);
    std::memcpy(&top, bytes + 8, sizeof top);
    const int biased = top & 0x7fff;
    if (biased == 0x7fff) throw std::logic_error("exact sums: a term that is not finite");
    const int shift = (biased == 0 ? 1 : biased) - 16383 - 63 + kScale;
    const mpz_ptr z = sums_[i].backend().data();
    if (x > 0 && shift >= 0 && mpz_sgn(z) >= 0) {
      add_magnitude(z, m, shift);
      return;
    }
    Integer v(m);  // the general case (a negative term or total, a term below 2^-1074)
    if (shift >= 0) {
      v <<= shift;
    } else {
      if (shift <= -64 || (m & ((std::uint64_t{1} << -shift) - 1)) != 0)
        throw std::logic_error("exact sums: a term finer than 2^-1138");
      v >>= -shift;
    }
    if (x < 0)
      sums_[i] -= v;
    else
      sums_[i] += v;
  }

  // Another's sums, index by index (exact).
  void add(const ExactSums& other) {
    if (other.size() != size()) throw std::logic_error("exact sums: sizes differ");
    for (std::size_t i = 0; i < size(); ++i) sums_[i] += other.sums_[i];
  }

  // Each sum rounded once to a double in the FPU's current direction (a bounds pass's).
  std::vector<double> rounded() const {
    const int mode = std::fegetround();
    const mpfr_rnd_t rnd = mode == FE_DOWNWARD ? MPFR_RNDD : mode == FE_UPWARD ? MPFR_RNDU : MPFR_RNDN;
    std::vector<double> out(size(), 0.0);
    mpfr_t r;
    mpfr_init2(r, 64);
    for (std::size_t i = 0; i < size(); ++i) {
      const mpz_srcptr z = sums_[i].backend().data();
      const auto bits = static_cast<mpfr_prec_t>(mpz_sizeinbase(z, 2));
      mpfr_set_prec(r, bits < 64 ? 64 : bits + 1);
      mpfr_set_z(r, z, MPFR_RNDN);  // exact at this precision
      mpfr_div_2ui(r, r, kScale, MPFR_RNDN);  // exact: the exponent only
      out[i] = mpfr_get_d(r, rnd);
    }
    mpfr_clear(r);
    return out;
  }

  // As 64-bit words and back (checkpoints, MPI ranks): per sum, (limbs << 1 | negative), then
  // the magnitude's limbs, least significant first.
  std::vector<std::uint64_t> packed() const {
    std::vector<std::uint64_t> out;
    for (const Integer& s : sums_) {
      const mpz_srcptr z = s.backend().data();
      const std::size_t limbs = (mpz_sizeinbase(z, 2) + 63) / 64;
      const std::size_t head = out.size();
      out.push_back(0);
      out.resize(head + 1 + limbs);
      std::size_t written = 0;
      if (mpz_sgn(z) != 0) mpz_export(out.data() + head + 1, &written, -1, sizeof(std::uint64_t), 0, 0, z);
      out.resize(head + 1 + written);
      out[head] = static_cast<std::uint64_t>(written) << 1 | (mpz_sgn(z) < 0 ? 1 : 0);
    }
    return out;
  }
  // false when `words` do not hold n sums
  bool unpack(const std::vector<std::uint64_t>& words, std::size_t n) {
    std::vector<Integer> sums(n);
    std::size_t at = 0;
    for (std::size_t i = 0; i < n; ++i) {
      if (at >= words.size()) return false;
      const std::uint64_t limbs = words[at] >> 1;
      const bool negative = words[at] & 1;
      ++at;
      if (limbs > words.size() - at) return false;
      mpz_ptr z = sums[i].backend().data();
      mpz_import(z, limbs, -1, sizeof(std::uint64_t), 0, 0, words.data() + at);
      if (negative) mpz_neg(z, z);
      at += limbs;
    }
    if (at != words.size()) return false;
    sums_ = std::move(sums);
    return true;
  }

 private:
  static_assert(GMP_NUMB_BITS == 64 && GMP_NAIL_BITS == 0, "exact sums: 64-bit GMP limbs");
  // z += m 2^shift for z >= 0, in place on z's limbs (no temporary): the bounds passes' blocks
  // arrive here thousands of times per level.
  static void add_magnitude(mpz_ptr z, std::uint64_t m, int shift) {
    const auto k = static_cast<mp_size_t>(shift / 64);
    const int b = shift % 64;
    const mp_limb_t lo = m << b, hi = b ? m >> (64 - b) : 0;
    const mp_size_t old = static_cast<mp_size_t>(mpz_size(z));
    const mp_size_t need = std::max<mp_size_t>(old, k + 2) + 1;  // one limb for the carry
    mp_limb_t* p = mpz_limbs_modify(z, need);
    for (mp_size_t j = old; j < need; ++j) p[j] = 0;
    p[k] += lo;
    mp_limb_t carry = p[k] < lo;
    const mp_limb_t t = p[k + 1] + hi;
    mp_limb_t next = t < hi;
    p[k + 1] = t + carry;
    next |= p[k + 1] < carry;
    for (mp_size_t j = k + 2; next && j < need; ++j) next = ++p[j] == 0;
    mp_size_t n = need;
    while (n > 0 && p[n - 1] == 0) --n;
    mpz_limbs_finish(z, n);
  }
  std::vector<Integer> sums_;
};

}  // namespace apx::engine

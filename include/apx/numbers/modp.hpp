// Integers modulo the prime 2^61 - 1: a fingerprint of an exact rational vector that equal
// vectors always share, so a filter keyed by it never misses an equality (merged mode's
// certified merging). Light.
#pragma once
#include <gmp.h>

#include <cstdint>
#include <optional>

#include "apx/numbers/rational.hpp"

namespace apx {

struct Zp {
  static constexpr std::uint64_t kP = (1ull << 61) - 1;
  std::uint64_t v = 0;
  static std::uint64_t reduce(unsigned __int128 x) {
    std::uint64_t r = static_cast<std::uint64_t>(x & kP) + static_cast<std::uint64_t>(x >> 61);
    return r >= kP ? r - kP : r;
  }
  Zp& operator+=(const Zp& o) {
    v += o.v;
    if (v >= kP) v -= kP;
    return *this;
  }
  Zp operator*(const Zp& o) const { return Zp{reduce(static_cast<unsigned __int128>(v) * o.v)}; }
  Zp& operator*=(const Zp& o) { return *this = *this * o; }
  Zp inverse() const {  // Fermat: v^(p-2); v != 0
    Zp r{1}, b = *this;
    for (std::uint64_t e = kP - 2; e; e >>= 1, b = b * b)
      if (e & 1) r = r * b;
    return r;
  }
  bool operator==(const Zp& o) const { return v == o.v; }
  bool operator!=(const Zp& o) const { return v != o.v; }
  // nullopt when the denominator is divisible by p (then no fingerprint exists).
  static std::optional<Zp> of(const Rational& q) {
    const auto* r = q.backend().data();
    std::uint64_t num = mpz_fdiv_ui(mpq_numref(r), kP), den = mpz_fdiv_ui(mpq_denref(r), kP);
    if (den == 0) return std::nullopt;
    return Zp{num} * Zp{den}.inverse();
  }
};

}  // namespace apx

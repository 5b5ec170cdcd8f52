#include "apx/numbers/rational.hpp"
#include "apx/common/hash.hpp"

#include <cctype>
#include <cstring>

namespace apx {

std::size_t rational_hash(const Rational& q) {
  const auto* r = q.backend().data();
  std::size_t h = mpz_size(mpq_numref(r)) * 31 + mpz_size(mpq_denref(r));
  if (mpz_size(mpq_numref(r))) h = hash::poly_step(h, mpz_getlimbn(mpq_numref(r), 0));
  if (mpz_size(mpq_denref(r))) h = hash::poly_step(h, mpz_getlimbn(mpq_denref(r), 0));
  return h;
}


namespace {
bool all_digits(const std::string& s) {
  if (s.empty()) return false;
  for (char c : s)
    if (!std::isdigit(static_cast<unsigned char>(c))) return false;
  return true;
}
// Base 10 always: boost's string constructor would read "025" as octal.
boost::multiprecision::mpz_int decimal_integer(const std::string& digits) {
  boost::multiprecision::mpz_int z;
  mpz_set_str(z.backend().data(), digits.c_str(), 10);
  return z;
}
Rational pow10(long e) {
  boost::multiprecision::mpz_int p;
  mpz_ui_pow_ui(p.backend().data(), 10, static_cast<unsigned long>(e));
  return Rational(p);
}
}  // namespace

std::string excerpt(const std::string& text, std::size_t max) {
  if (text.size() <= max) return text;
  return text.substr(0, max) + "...(" + std::to_string(text.size()) + " characters)";
}

namespace {
bool within_size(const Rational& q) {
  return mpz_sizeinbase(mpq_numref(q.backend().data()), 2) <= kMaxRationalBits &&
         mpz_sizeinbase(mpq_denref(q.backend().data()), 2) <= kMaxRationalBits;
}
}  // namespace

namespace {
// q, or nothing (TooLarge) when its numerator or denominator is over the bits allowed.
std::optional<Rational> sized(Rational q, bool negative, RationalError& err) {
  if (!within_size(q)) {
    err = RationalError::TooLarge;
    return std::nullopt;
  }
  err = RationalError::None;
  return negative ? Rational(-q) : q;
}

// digits/digits
std::optional<Rational> parse_fraction(const std::string& body, std::size_t slash, bool negative, RationalError& err) {
  std::string num = body.substr(0, slash), den = body.substr(slash + 1);
  if (!all_digits(num) || !all_digits(den)) return std::nullopt;
  boost::multiprecision::mpz_int n = decimal_integer(num), d = decimal_integer(den);
  if (d == 0) return std::nullopt;
  return sized(Rational(n, d), negative, err);
}

// An exponent's text, [+-] digits, into e; false when it is not one (TooLarge past 7 digits).
bool parse_exponent(const std::string& exps, long& e, RationalError& err) {
  bool eneg = false;
  std::size_t k = 0;
  if (exps[0] == '+' || exps[0] == '-') {
    eneg = exps[0] == '-';
    k = 1;
  }
  std::string ed = exps.substr(k);
  if (!all_digits(ed)) return false;
  if (ed.size() > 7) {
    err = RationalError::TooLarge;
    return false;
  }
  e = std::stol(ed);
  if (eneg) e = -e;
  return true;
}

// digits [. digits] [e|E [+-] digits]
std::optional<Rational> parse_decimal(const std::string& body, bool negative, RationalError& err) {
  std::string mant = body, exps;
  auto epos = body.find_first_of("eE");
  if (epos != std::string::npos) {
    mant = body.substr(0, epos);
    exps = body.substr(epos + 1);
    if (exps.empty()) return std::nullopt;
  }
  std::string ip = mant, fp;
  auto dot = mant.find('.');
  if (dot != std::string::npos) {
    ip = mant.substr(0, dot);
    fp = mant.substr(dot + 1);
  }
  if (ip.empty() && fp.empty()) return std::nullopt;
  if (!ip.empty() && !all_digits(ip)) return std::nullopt;
  if (!fp.empty() && !all_digits(fp)) return std::nullopt;
  if (dot != std::string::npos && ip.empty() && fp.empty()) return std::nullopt;
  long e = 0;
  if (!exps.empty() && !parse_exponent(exps, e, err)) return std::nullopt;
  std::string digits = ip + fp;
  e -= static_cast<long>(fp.size());
  if (e > kMaxDecimalExponent || e < -kMaxDecimalExponent) {
    err = RationalError::TooLarge;
    return std::nullopt;
  }
  boost::multiprecision::mpz_int m = decimal_integer(digits.empty() ? std::string("0") : digits);
  Rational q(m);
  if (e >= 0)
    q *= pow10(e);
  else
    q /= pow10(-e);
  return sized(q, negative, err);
}
}  // namespace

std::optional<Rational> parse_rational(const std::string& text, RationalError* why) {
  RationalError dummy;
  RationalError& err = why ? *why : dummy;
  err = RationalError::Syntax;
  const std::string& s = text;
  if (s.empty()) return std::nullopt;
  if (s.size() > kMaxRationalChars) {
    err = RationalError::TooLarge;
    return std::nullopt;
  }
  bool negative = false;
  std::size_t i = 0;
  if (s[0] == '-' || s[0] == '+') {
    negative = s[0] == '-';
    i = 1;
  }
  const std::string body = s.substr(i);
  const auto slash = body.find('/');
  return slash != std::string::npos ? parse_fraction(body, slash, negative, err) : parse_decimal(body, negative, err);
}

std::string to_display(const Rational& q) {
  if (mpz_sizeinbase(mpq_numref(q.backend().data()), 10) + mpz_sizeinbase(mpq_denref(q.backend().data()), 10) <= 40) {
    std::string exact = q.str();
    if (exact.size() <= 24) return exact;
  }
  return boost::multiprecision::mpf_float_50(q).str(20);
}

}  // namespace apx

namespace apx {
std::string exact_decimal(double x) {
  if (x == 0) return "0";
  Rational q(x);  // exact: mpq_set_d
  const auto* r = q.backend().data();
  // denominator 2^k: x = num * 5^k / 10^k
  const std::size_t k = mpz_scan1(mpq_denref(r), 0);
  mpz_t digits;
  mpz_init(digits);
  mpz_ui_pow_ui(digits, 5, k);
  mpz_mul(digits, digits, mpq_numref(r));
  const bool negative = mpz_sgn(digits) < 0;
  mpz_abs(digits, digits);
  char* raw = mpz_get_str(nullptr, 10, digits);
  std::string d(raw);
  void (*release)(void*, std::size_t);
  mp_get_memory_functions(nullptr, nullptr, &release);
  release(raw, std::strlen(raw) + 1);
  mpz_clear(digits);
  if (k > 0) {
    if (d.size() <= k) d = std::string(k - d.size() + 1, '0') + d;
    d.insert(d.size() - k, ".");
    while (d.back() == '0') d.pop_back();
    if (d.back() == '.') d.pop_back();
  }
  return negative ? "-" + d : d;
}
}  // namespace apx

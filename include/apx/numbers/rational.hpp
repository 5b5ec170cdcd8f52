// Exact rationals: the only number type that model and policy files are read into.
#pragma once
#include <boost/multiprecision/gmp.hpp>
#include <optional>
#include <string>

namespace apx {

// Expression templates off: `auto x = a * b;` then holds a value, not an unevaluated expression.
using Rational = boost::multiprecision::number<boost::multiprecision::gmp_rational,
                                               boost::multiprecision::et_off>;

enum class RationalError { None, Syntax, TooLarge };

// Parses an integer ("3"), a fraction ("9/10") or a decimal ("0.125", "1e-3", "-0.54")
// into the exact rational it spells. Returns nullopt for anything else ("1/0", "nan", ""), and
// (why = TooLarge) for texts over kMaxRationalChars characters, a decimal exponent beyond
// +-kMaxDecimalExponent, or a value whose numerator or denominator (in lowest terms) has more
// than kMaxRationalBits bits. The limits are consistent: every value accepted prints (str())
// as a text that is accepted again, so apx reads back every number it writes.
std::optional<Rational> parse_rational(const std::string& text, RationalError* why = nullptr);
constexpr std::size_t kMaxRationalBits = 800000;   // about 240000 decimal digits
constexpr std::size_t kMaxRationalChars = 500000;  // > "n/d" at kMaxRationalBits each
constexpr long kMaxDecimalExponent = 100000;

// The first characters of a long text, for messages ("0.33333...(1000002 characters)").
std::string excerpt(const std::string& text, std::size_t max = 40);

// The exact decimal expansion of a finite double (every double is m 2^e, so it has one):
// "0.1000000000000000055511151231257827021181583404541015625" for 0.1.
std::string exact_decimal(double x);

// A hash of q's value (hash tables of rationals; equal values hash alike): the sizes and the
// lowest limbs of numerator and denominator.
std::size_t rational_hash(const Rational& q);

// Decimal rendering of a rational for messages (exact when short, else ~20 digits).
std::string to_display(const Rational& q);

}  // namespace apx

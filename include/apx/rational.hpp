// Exact rationals: the only number type that model and policy files are read into.
#pragma once
#include <boost/multiprecision/gmp.hpp>
#include <optional>
#include <string>

namespace apx {

// Expression templates off: `auto x = a * b;` then holds a value, not an unevaluated expression.
using Rational = boost::multiprecision::number<boost::multiprecision::gmp_rational,
                                               boost::multiprecision::et_off>;

// Parses an integer ("3"), a fraction ("9/10") or a decimal ("0.125", "1e-3", "-0.54")
// into the exact rational it spells. Returns nullopt for anything else ("1/0", "nan", "").
std::optional<Rational> parse_rational(const std::string& text);

// Decimal rendering of a rational for messages (exact when short, else ~20 digits).
std::string to_display(const Rational& q);

}  // namespace apx

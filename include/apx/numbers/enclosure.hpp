// What a computed number is: its arithmetic, and its enclosure. Light (no MPFI, no CGAL), so
// every layer can name results without including the engine.
#pragma once
#include <string>

namespace apx {

enum class Arithmetic {
  Exact,     // rational probabilities and derivatives; logarithms enclosed by MPFI
  Interval,  // certified intervals: double intervals (CGAL) at <=53 bits, else MPFI
  Double     // plain doubles: fast, uncertified
};

inline const char* arithmetic_name(Arithmetic a) {
  switch (a) {
    case Arithmetic::Exact: return "exact";
    case Arithmetic::Interval: return "interval";
    case Arithmetic::Double: return "double";
  }
  return "?";
}

// One certified (or, for double, uncertified) enclosure of a real number.
struct Enclosure {
  std::string lower, upper;  // decimal, rounded outward
  double lo = 0, hi = 0;     // the same enclosure rounded outward to doubles
  double width_up = 0;       // upper - lower, rounded up (exact even when lo == hi as doubles)
  bool contains(double x) const { return lo <= x && x <= hi; }
  double width() const { return width_up; }
};

// [lo, hi] as an enclosure (17 digits, rounded outward).
Enclosure enclosure_of_bounds(double lo, double hi);
// An uncertified double: lower == upper (17 digits).
Enclosure enclosure_of(double x);

}  // namespace apx

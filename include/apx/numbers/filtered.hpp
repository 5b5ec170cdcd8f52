// Filtered equality of exact vectors known through enclosures, in the shape of CGAL's
// Filtered_predicate: cheap tests first, the exact one only where they cannot decide.
#pragma once
#include <vector>

#include "apx/numbers/traits.hpp"
#include "apx/numbers/uncertain.hpp"

namespace apx {

// The interval filter: False when some entries are disjoint (the exact values differ there),
// Unknown otherwise. Overlap never proves equality, so it never answers True.
template <class T>
Uncertain intervals_equal(const std::vector<T>& a, const std::vector<T>& b) {
  if (a.size() != b.size()) return Uncertain::False;
  for (std::size_t i = 0; i < a.size(); ++i)
    if (!NumberTraits<T>::overlap(a[i], b[i])) return Uncertain::False;
  return Uncertain::Unknown;
}

// Whether two exact vectors are equal, given equal fingerprints mod p (a necessary condition
// the caller checked) and their enclosures: the interval filter, then `exact_equal()` only
// when the filter answers Unknown. `decided_exactly` is set when the exact test ran.
template <class T, class ExactEqual>
bool filtered_equal(const std::vector<T>& a, const std::vector<T>& b, ExactEqual exact_equal, bool& decided_exactly) {
  decided_exactly = false;
  switch (intervals_equal(a, b)) {
    case Uncertain::False: return false;
    case Uncertain::True: return true;
    case Uncertain::Unknown: break;
  }
  decided_exactly = true;
  return exact_equal();
}

}  // namespace apx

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

// Which stage of a filtered equality decided it.
enum class FilterStage { Fingerprint, Interval, Exact };

// Whether two exact vectors, known through fingerprints and enclosures, are equal:
//   1. fingerprints (equal vectors always share theirs): disagreeing ones decide False;
//   2. the interval filter: disjoint entries decide False;
//   3. exact_equal(), only when the filter answers Unknown.
// `decided_by` names the stage that answered.
template <class T, class ExactEqual>
bool filtered_equal(bool fingerprints_agree, const std::vector<T>& a, const std::vector<T>& b, ExactEqual exact_equal,
                    FilterStage& decided_by) {
  decided_by = FilterStage::Fingerprint;
  if (!fingerprints_agree) return false;
  decided_by = FilterStage::Interval;
  switch (intervals_equal(a, b)) {
    case Uncertain::False: return false;
    case Uncertain::True: return true;
    case Uncertain::Unknown: break;
  }
  decided_by = FilterStage::Exact;
  return exact_equal();
}

}  // namespace apx

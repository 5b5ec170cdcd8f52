// Catch2 checks shared by the unit tests (helpers.hpp stays free of Catch2: the fuzz harnesses
// include it).
#pragma once
#include <string>

#include <catch2/catch.hpp>

#include "helpers.hpp"

namespace apx::test {

// a and b (the same quantity in two arithmetics or modes) count the same sequences and their
// enclosures overlap entry by entry.
inline void require_overlap(const EngineResult& a, const EngineResult& b, const std::string& what) {
  INFO(what);
  CHECK(a.sequences == b.sequences);
  CHECK(overlaps(a.entropy, b.entropy));
  for (std::size_t i = 0; i < a.gradient.size(); ++i) CHECK(overlaps(a.gradient[i], b.gradient[i]));
  for (std::size_t i = 0; i < a.hessian.size(); ++i) CHECK(overlaps(a.hessian[i], b.hessian[i]));
}

}  // namespace apx::test

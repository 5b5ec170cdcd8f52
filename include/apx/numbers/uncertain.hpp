// A three-valued answer, as CGAL's Uncertain<bool>: what a cheap (interval) test decided, or
// that it could not decide and exact arithmetic must. Filtered predicates return it, and their
// callers fall back to the exact test only on Unknown.
#pragma once

namespace apx {

enum class Uncertain { False, True, Unknown };

}  // namespace apx

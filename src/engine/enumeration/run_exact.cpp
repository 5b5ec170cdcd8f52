// The enumeration in exact arithmetic (rationals, MPFI logarithms): its explicit instantiation.
#include <algorithm>

#include "enumerate.hpp"

namespace apx::engine {

template EngineResult enumerate<ExactArith>(const Model&, const Policy&, const EngineOptions&, double);

EngineResult enumerate_exact(const Model& m, const Policy& p, const EngineOptions& o, double tree_nodes) {
  const MpfiPrecision precision(o.precision_bits);
  return enumerate<ExactArith>(m, p, o, tree_nodes);
}

}  // namespace apx::engine

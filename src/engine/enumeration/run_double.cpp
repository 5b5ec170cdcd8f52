// The enumeration in uncertified doubles: its explicit instantiation.
#include <algorithm>

#include "enumerate.hpp"

namespace apx::engine {

template EngineResult enumerate<DoubleArith>(const Model&, const Policy&, const EngineOptions&, double);

EngineResult enumerate_double(const Model& m, const Policy& p, const EngineOptions& o, double tree_nodes) {
  // MPFI only for the softmax's enclosure
  const MpfiPrecision precision(128);
  return enumerate<DoubleArith>(m, p, o, tree_nodes);
}

}  // namespace apx::engine

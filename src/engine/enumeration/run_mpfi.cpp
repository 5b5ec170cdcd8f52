// The enumeration in certified MPFI intervals (above 53 bits): its explicit instantiation.
#include <algorithm>

#include "enumerate.hpp"

namespace apx::engine {

template EngineResult enumerate<MpfiArith>(const Model&, const Policy&, const EngineOptions&, double);

EngineResult enumerate_mpfi(const Model& m, const Policy& p, const EngineOptions& o, double tree_nodes) {
  const MpfiPrecision precision(o.precision_bits);
  return enumerate<MpfiArith>(m, p, o, tree_nodes);
}

}  // namespace apx::engine

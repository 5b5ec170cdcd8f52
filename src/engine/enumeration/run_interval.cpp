// The enumeration in certified double intervals (CGAL): its explicit instantiation.
#include <algorithm>

#include "apx/numbers/interval.hpp"
#include "enumerate.hpp"

namespace apx::engine {

template EngineResult enumerate<IntervalArith>(const Model&, const Policy&, const EngineOptions&, double);

EngineResult enumerate_interval(const Model& m, const Policy& p, const EngineOptions& o, double tree_nodes) {
  // MPFI only for the softmax's enclosure
  const MpfiPrecision precision(std::max(o.precision_bits, 128));
  const IntervalArith::ThreadScope rounding;  // upward for this thread; workers hold their own
  return enumerate<IntervalArith>(m, p, o, tree_nodes);
}

}  // namespace apx::engine

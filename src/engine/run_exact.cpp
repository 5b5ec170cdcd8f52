// The enumeration in exact arithmetic (rationals, MPFI logarithms): its explicit instantiation.
#include "enumerate.hpp"

namespace apx::engine {

template EngineResult enumerate<ExactArith>(const Model&, const Policy&, const EngineOptions&, double);

EngineResult enumerate_exact(const Model& m, const Policy& p, const EngineOptions& o, double tree_nodes) {
  return enumerate<ExactArith>(m, p, o, tree_nodes);
}

}  // namespace apx::engine

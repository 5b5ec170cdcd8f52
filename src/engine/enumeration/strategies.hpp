// The enumeration in each arithmetic, tree or merged by opts.mode (Mode::Tree or Mode::Merged):
// one explicit instantiation file per arithmetic (run_exact.cpp, run_interval.cpp,
// run_mpfi.cpp, run_double.cpp), so evaluate.cpp needs neither MPFI nor CGAL.
// tree_nodes: the exact node count of a tree run (estimate_work), for its time guard. Each holds
// the MPFI precision of its run (MpfiPrecision: o.precision_bits; 128 for the softmax's
// enclosure in double and double-interval runs).
#pragma once
#include "apx/engine/engine.hpp"

namespace apx::engine {

EngineResult enumerate_exact(const Model& m, const Policy& p, const EngineOptions& o, double tree_nodes);
EngineResult enumerate_interval(const Model& m, const Policy& p, const EngineOptions& o, double tree_nodes);  // <= 53 bits
EngineResult enumerate_mpfi(const Model& m, const Policy& p, const EngineOptions& o, double tree_nodes);      // > 53 bits
EngineResult enumerate_double(const Model& m, const Policy& p, const EngineOptions& o, double tree_nodes);

}  // namespace apx::engine

// What every long computation shares: progress reports, the interrupt flag, and the fixed
// limits. Light; the projections behind refusals and ETAs are in projection.hpp.
#pragma once
#include <functional>
#include <string>

namespace apx {

// Called with the fraction done (0..1) and a short stage name; may be empty.
using ProgressFn = std::function<void(double fraction, const std::string& stage)>;

// Set from a signal handler; the engine stops at its next check.
void request_interrupt();
void clear_interrupt();
// Throws Interrupted when Ctrl-C was requested (for long loops outside the engine).
void throw_if_interrupted();
bool interrupt_requested();

// Horizons beyond this are refused outright (WorkRefused).
constexpr int kMaxHorizon = 100000;
double default_max_memory();  // 60% of physical memory, in bytes

}  // namespace apx

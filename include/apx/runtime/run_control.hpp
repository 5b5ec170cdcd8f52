// What every long computation shares: progress reports, the interrupt flag, and the fixed
// limits. Light; the projections behind refusals and ETAs are in projection.hpp.
#pragma once
#include <atomic>
#include <functional>
#include <string>

namespace apx {

// Called with the fraction done (0..1) and a short stage name; may be empty.
using ProgressFn = std::function<void(double fraction, const std::string& stage)>;

// Set from a signal handler; the engine stops at its next check. The engine never clears it:
// a Ctrl-C between two engine calls (a command that runs several) still stops the next one.
// Whoever handles the interruption clears it (the Python module, before each call).
void request_interrupt();
void clear_interrupt();
// Throws Interrupted when Ctrl-C was requested or the calling thread's computation was
// cancelled (CancelScope); for long loops outside the engine too.
void throw_if_interrupted();
bool interrupt_requested();

// Within this scope, on this thread, interrupt_requested() is also true once `cancelled` is, or
// once an outer scope's flag is: a computation stops its own workers (a failed pass stops its
// partner, a failed task its siblings) without touching the user's interrupt flag, so that the
// next computation starts clean. `outer` is the scope the cancellation nests in: by default this
// thread's innermost one; a worker thread passes its caller's (current() read there), so that
// cancelling the caller's computation stops the worker's too.
class CancelScope {
 public:
  explicit CancelScope(const std::atomic<bool>& cancelled) : CancelScope(cancelled, current()) {}
  CancelScope(const std::atomic<bool>& cancelled, const CancelScope* outer);
  ~CancelScope();
  CancelScope(const CancelScope&) = delete;
  CancelScope& operator=(const CancelScope&) = delete;
  static const CancelScope* current();  // this thread's innermost scope, or nullptr
  bool cancelled() const;               // this scope's flag or an outer one's

 private:
  const std::atomic<bool>* flag_;
  const CancelScope* outer_;
  const CancelScope* previous_;  // this thread's innermost scope before this one
};

// Per-level checkpoints of bounds mode and the directed optimum (--checkpoint FILE): after each
// level of its forward induction, each pass writes its whole state to `file` + ".lower",
// ".upper" or ".double" (whole: a kill leaves the previous level's), headed by `tag` (a
// fingerprint of the inputs the result depends on). With `resume`, a pass whose file carries
// the tag continues after the level recorded there, to the bytes of an uninterrupted run;
// without, a fresh run first removes the pass's old file.
struct LevelCheckpoint {
  std::string file;  // empty: none
  std::string tag;
  bool resume = false;
  // after a level is recorded, on the pass's thread: the pass ("lower", "upper" or "double"), the
  // levels it has built, of how many
  std::function<void(const std::string& pass, int built, int levels)> on_saved;
  bool enabled() const { return !file.empty(); }
};

// Horizons beyond this are refused outright (WorkRefused), but for the infinite one.
constexpr int kMaxHorizon = 100000;
// T = infinity (`--horizon inf`): bounds at any horizon only (BoundsOptions::frontier).
constexpr int kInfiniteHorizon = 2147483647;
// The bytes this process may use: physical memory, or less where a process limit (RLIMIT_AS,
// RLIMIT_DATA: ulimit -v, prlimit) or the cgroup's memory limit (a container) is lower.
double memory_available();
double default_max_memory();  // 60% of memory_available(), in bytes
// Makes an allocation failure inside GMP (and MPFR) throw std::bad_alloc instead of abort(),
// so that it ends the run with the CLI's exit 3. Call once, before any GMP number exists (the
// CLI's main, the tests' main); not in the Python module, where another extension (gmpy2) may
// have installed allocators of its own that numbers alive now were made with.
void throw_on_gmp_allocation_failure();

}  // namespace apx

#include "apx/run_control.hpp"

#include <unistd.h>

#include <atomic>

#include "apx/error.hpp"

namespace apx {

namespace {
std::atomic<bool> g_interrupt{false};
}  // namespace

void request_interrupt() { g_interrupt.store(true); }
void clear_interrupt() { g_interrupt.store(false); }
bool interrupt_requested() { return g_interrupt.load(std::memory_order_relaxed); }
void throw_if_interrupted() {
  if (interrupt_requested()) throw Interrupted();
}

double default_max_memory() {
  long pages = sysconf(_SC_PHYS_PAGES), page = sysconf(_SC_PAGE_SIZE);
  if (pages <= 0 || page <= 0) return 4.0 * (1 << 30);
  return 0.6 * static_cast<double>(pages) * static_cast<double>(page);
}

}  // namespace apx

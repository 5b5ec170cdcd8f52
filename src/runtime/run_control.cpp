#include "apx/runtime/run_control.hpp"

#include <gmp.h>
#include <sys/resource.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cstdlib>
#include <fstream>
#include <new>

#include "apx/common/error.hpp"

namespace apx {

namespace {
std::atomic<bool> g_interrupt{false};
thread_local const CancelScope* t_scope = nullptr;  // this thread's innermost CancelScope
}  // namespace

void request_interrupt() { g_interrupt.store(true); }
void clear_interrupt() { g_interrupt.store(false); }
bool interrupt_requested() { return g_interrupt.load(std::memory_order_relaxed) || (t_scope && t_scope->cancelled()); }

CancelScope::CancelScope(const std::atomic<bool>& cancelled, const CancelScope* outer)
    : flag_(&cancelled), outer_(outer), previous_(t_scope) {
  t_scope = this;
}
CancelScope::~CancelScope() { t_scope = previous_; }
const CancelScope* CancelScope::current() { return t_scope; }
bool CancelScope::cancelled() const {
  for (const CancelScope* s = this; s; s = s->outer_)
    if (s->flag_->load(std::memory_order_relaxed)) return true;
  return false;
}
void throw_if_interrupted() {
  if (interrupt_requested()) throw Interrupted();
}

double memory_available() {
  long pages = sysconf(_SC_PHYS_PAGES), page = sysconf(_SC_PAGE_SIZE);
  double bytes = pages > 0 && page > 0 ? static_cast<double>(pages) * static_cast<double>(page) : 4.0 * (1 << 30);
  // a process limit (ulimit -v, -d; prlimit) or a container's cgroup limit below the machine's
  for (int resource : {RLIMIT_AS, RLIMIT_DATA}) {
    struct rlimit r {};
    if (getrlimit(resource, &r) == 0 && r.rlim_cur != RLIM_INFINITY) bytes = std::min(bytes, static_cast<double>(r.rlim_cur));
  }
  for (const char* file : {"/sys/fs/cgroup/memory.max", "/sys/fs/cgroup/memory/memory.limit_in_bytes"}) {
    std::ifstream in(file);
    double limit = 0;
    if (in >> limit && limit > 0) bytes = std::min(bytes, limit);  // "max" (no limit) does not read as a number
  }
  return bytes;
}

double default_max_memory() { return 0.6 * memory_available(); }

namespace {
// GMP's own allocators abort() when memory runs out; these throw std::bad_alloc instead, which
// unwinds through GMP's and MPFR's frames (x86-64 code carries unwind tables) to the run's
// caller. What GMP held at that point leaks; the run is over anyway.
void* gmp_allocate(std::size_t n) {
  void* p = std::malloc(n);
  if (!p) throw std::bad_alloc();
  return p;
}
void* gmp_reallocate(void* old, std::size_t, std::size_t n) {
  void* p = std::realloc(old, n);
  if (!p) throw std::bad_alloc();
  return p;
}
void gmp_free(void* p, std::size_t) { std::free(p); }
}  // namespace

void throw_on_gmp_allocation_failure() { mp_set_memory_functions(gmp_allocate, gmp_reallocate, gmp_free); }

}  // namespace apx

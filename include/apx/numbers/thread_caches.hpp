// MPFR keeps caches per thread (its constants: log 2, pi, Euler's) that a thread's exit does not
// free. A worker thread of the engine holds one of these for its lifetime, so that a process
// running many runs (Python, the tests) does not leak them thread by thread.
#pragma once

namespace apx {

struct MpfrThreadCaches {
  MpfrThreadCaches() = default;
  MpfrThreadCaches(const MpfrThreadCaches&) = delete;
  MpfrThreadCaches& operator=(const MpfrThreadCaches&) = delete;
  ~MpfrThreadCaches();  // mpfr_free_cache2(MPFR_FREE_LOCAL_CACHE)
};

}  // namespace apx

// The one task runner of apx: the enumeration's tasks, bounds mode's two passes and the
// sampler's chunks all run through run_tasks, and the enumeration's fixed-order sums through
// run_tasks_in_order. Light: the standard library's threads and run_control.hpp.
#pragma once
#include <algorithm>
#include <atomic>
#include <condition_variable>
#include <cstddef>
#include <exception>
#include <memory>
#include <mutex>
#include <thread>
#include <vector>

#include "apx/numbers/thread_caches.hpp"
#include "apx/runtime/run_control.hpp"

namespace apx {

// What a worker holds for its life when the caller names nothing.
struct NoWorkerState {};

// fn(i) for every task i in [0, n) on min(threads, n) workers (at least one), which take the
// tasks in increasing order. The caller's thread is the first worker; each other worker is a
// thread of its own that holds MpfrThreadCaches (freed when it ends). Every worker holds a
// WorkerState for its life: an arithmetic's per-thread state (the interval rounding).
// The first task to fail stops the others: no task starts after it, the running ones find
// interrupt_requested() true at their next check (a CancelScope nested in the caller's), and its
// exception is rethrown on the caller once every worker has ended. With one worker the tasks
// simply run in order on the caller's thread.
template <class WorkerState = NoWorkerState, class Fn>
void run_tasks(int threads, std::size_t n, Fn&& fn) {
  const std::size_t workers = std::min<std::size_t>(static_cast<std::size_t>(std::max(threads, 1)), std::max<std::size_t>(n, 1));
  if (workers == 1) {
    [[maybe_unused]] const WorkerState state;
    for (std::size_t i = 0; i < n; ++i) fn(i);
    return;
  }
  std::atomic<std::size_t> next{0};
  std::atomic<bool> cancelled{false};
  std::exception_ptr error;
  std::mutex error_mutex;
  auto fail = [&](std::exception_ptr e) {
    const std::lock_guard<std::mutex> lock(error_mutex);
    if (!error) error = std::move(e);
    next.store(n);
    cancelled.store(true);
  };
  const CancelScope* caller = CancelScope::current();
  auto work = [&] {
    const CancelScope scope(cancelled, caller);
    [[maybe_unused]] const WorkerState state;
    for (std::size_t i; (i = next.fetch_add(1)) < n;) {
      try {
        fn(i);
      } catch (...) {
        fail(std::current_exception());
        return;
      }
    }
  };
  std::vector<std::thread> pool;
  pool.reserve(workers - 1);
  try {
    for (std::size_t t = 1; t < workers; ++t)
      pool.emplace_back([&work] {
        const MpfrThreadCaches caches;
        work();
      });
  } catch (...) {  // a thread could not start (std::system_error): stop, join the others
    fail(std::current_exception());
  }
  work();
  for (auto& th : pool) th.join();
  if (error) std::rethrow_exception(error);
}

// work(i, buffer) for every task i in [0, n) through run_tasks, each into a Buffer from a small
// pool (make() creates one when none is free), then fold(buffer) in task order, which adds the
// buffer to the totals and zeroes it for reuse: the same sums for every thread count, without
// one buffer per task. Workers take tasks in increasing order, so the one waiting for its turn
// has every earlier task taken by a running worker; a task whose make, work or fold fails
// releases the waiting ones.
template <class Buffer, class WorkerState = NoWorkerState, class Make, class Work, class Fold>
void run_tasks_in_order(int threads, std::size_t n, Make&& make, Work&& work, Fold&& fold) {
  std::mutex mutex;
  std::condition_variable folded_cv;
  std::size_t folded = 0;  // tasks [0, folded) are in the totals
  bool failed = false;
  std::vector<std::unique_ptr<Buffer>> pool;
  run_tasks<WorkerState>(threads, n, [&](std::size_t i) {
    std::unique_ptr<Buffer> b;
    {
      const std::lock_guard<std::mutex> lock(mutex);
      if (!pool.empty()) {
        b = std::move(pool.back());
        pool.pop_back();
      }
    }
    try {
      if (!b) b = make();
      work(i, *b);
      std::unique_lock<std::mutex> lock(mutex);
      folded_cv.wait(lock, [&] { return folded == i || failed; });
      if (failed) return;
      fold(*b);
      pool.push_back(std::move(b));
      ++folded;
      folded_cv.notify_all();
    } catch (...) {  // make, work or fold failed: release the tasks waiting for their turn
      const std::lock_guard<std::mutex> lock(mutex);
      failed = true;
      folded_cv.notify_all();
      throw;  // run_tasks rethrows it on the caller
    }
  });
}

}  // namespace apx

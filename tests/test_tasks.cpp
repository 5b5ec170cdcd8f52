// The one task runner (include/apx/runtime/tasks.hpp): every task once, the workers' state,
// the first failure stopping the others and reaching the caller, cancellation nested in the
// caller's, and the fixed-order fold.
#include <atomic>
#include <chrono>
#include <mutex>
#include <stdexcept>
#include <thread>
#include <vector>

#include <catch2/catch.hpp>

#include "apx/common/error.hpp"
#include "apx/runtime/run_control.hpp"
#include "apx/runtime/tasks.hpp"

using namespace apx;

namespace {
std::atomic<int> g_states{0};
struct CountedState {  // a WorkerState that counts the workers holding one
  CountedState() { ++g_states; }
};

// Waits (boundedly) until interrupt_requested() turns true on this thread; whether it did.
bool sees_cancellation() {
  for (int k = 0; k < 20000; ++k) {
    if (interrupt_requested()) return true;
    std::this_thread::sleep_for(std::chrono::microseconds(100));
  }
  return false;
}
}  // namespace

TEST_CASE("run_tasks runs every task once, on at most min(threads, n) workers", "[tasks][threads]") {
  for (int threads : {0, 1, 2, 5})
    for (std::size_t n : {0u, 1u, 3u, 100u}) {
      std::vector<std::atomic<int>> runs(n);
      g_states = 0;
      run_tasks<CountedState>(threads, n, [&](std::size_t i) { ++runs[i]; });
      for (std::size_t i = 0; i < n; ++i) CHECK(runs[i] == 1);
      const int workers = static_cast<int>(std::min<std::size_t>(std::max(threads, 1), std::max<std::size_t>(n, 1)));
      CHECK(g_states == workers);
    }
}

TEST_CASE("run_tasks: the first failure stops the others and is rethrown on the caller", "[tasks][threads]") {
  for (int threads : {1, 2, 4}) {
    std::atomic<int> started{0}, cancelled_seen{0};
    auto task = [&](std::size_t i) {
      ++started;
      if (i == 0) throw std::runtime_error("task 0 failed");
      if (threads > 1 && sees_cancellation()) {  // a running sibling is told to stop
        ++cancelled_seen;
        throw Interrupted();
      }
    };
    try {
      run_tasks(threads, 1000, task);
      FAIL("no exception reached the caller");
    } catch (const std::runtime_error& e) {
      CHECK(std::string(e.what()) == "task 0 failed");  // the first failure, not a sibling's Interrupted
    }
    CHECK(started < 1000);  // no task started after the failure was seen
    if (threads == 1) CHECK(started == 1);
    CHECK(cancelled_seen <= threads - 1);
    CHECK_FALSE(interrupt_requested());  // the user's flag untouched; the caller's scope gone
  }
}

TEST_CASE("run_tasks: the workers' cancellation nests in the caller's", "[tasks][threads]") {
  std::atomic<bool> outer{false};
  const CancelScope scope(outer);
  std::atomic<int> saw{0};
  // task 0 cancels the caller's computation; every task then sees it, on every worker
  CHECK_THROWS_AS(run_tasks(3, 3,
                            [&](std::size_t i) {
                              if (i == 0) outer = true;
                              if (sees_cancellation()) ++saw;
                              throw_if_interrupted();
                            }),
                  Interrupted);
  CHECK(saw >= 1);
  outer = false;
  CHECK_FALSE(interrupt_requested());
  CHECK_NOTHROW(run_tasks(3, 10, [](std::size_t) { throw_if_interrupted(); }));
}

TEST_CASE("run_tasks_in_order folds in task order; a failing make, work or fold releases the waiting tasks", "[tasks][threads]") {
  struct Buffer {
    std::size_t task = 0;
  };
  for (int threads : {1, 2, 4}) {
    std::vector<std::size_t> order;
    std::atomic<int> made{0};
    run_tasks_in_order<Buffer>(
        threads, 200,
        [&] {
          ++made;
          return std::make_unique<Buffer>();
        },
        [&](std::size_t i, Buffer& b) {
          if (i % 7 == 0) std::this_thread::sleep_for(std::chrono::microseconds(200));  // out of step
          b.task = i;
        },
        [&](Buffer& b) { order.push_back(b.task); });
    REQUIRE(order.size() == 200);
    for (std::size_t i = 0; i < order.size(); ++i) CHECK(order[i] == i);
    CHECK(made <= threads);  // a worker holds one buffer at a time: reused, not one per task
  }
  for (const char* where : {"work 40", "fold 40", "make 2"}) {
    const std::string w = where;
    auto fails = [&] {
      std::atomic<int> made{0};
      // two workers: task 0 holds its buffer a while, so task 1 makes a second one, which fails
      // late: by then task 0 is folded and its worker has taken task 2, waiting for task 1's turn
      run_tasks_in_order<Buffer>(
          2, 100,
          [&] {
            if (++made == 2 && w == "make 2") {
              std::this_thread::sleep_for(std::chrono::milliseconds(60));
              throw std::runtime_error("make 2");
            }
            return std::make_unique<Buffer>();
          },
          [&](std::size_t i, Buffer& b) {
            b.task = i;
            if (i == 0) std::this_thread::sleep_for(std::chrono::milliseconds(20));
            if (i == 40 && w == "work 40") throw std::runtime_error("work 40");
          },
          [&](Buffer& b) {
            if (b.task == 40 && w == "fold 40") throw std::runtime_error("fold 40");
          });
    };
    CHECK_THROWS_WITH(fails(), where);  // and no task waits forever for a turn that never comes
  }
}

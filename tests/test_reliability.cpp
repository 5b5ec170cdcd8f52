// Faults inside a run: an allocation failure (std::bad_alloc) on a worker thread reaches the
// caller as that exception (the CLI turns it into exit 3), never std::terminate; and the memory
// budget follows the process's own limit.
#include <sys/resource.h>

#include <catch2/catch.hpp>

#include <atomic>
#include <new>
#include <thread>

#include "apx/engine/engine.hpp"
#include "apx/common/error.hpp"
#include "apx/runtime/run_control.hpp"
#include "helpers.hpp"

using namespace apx;
using namespace apx::test;

TEST_CASE("a std::bad_alloc on a worker thread reaches the caller", "[reliability]") {
  Model m = load_model(model_path("memory2.json"));
  Policy p = load_policy(model_path("memory2-policy.json"), m);
  const auto caller = std::this_thread::get_id();
  std::atomic<bool> thrown{false};
  EngineOptions o;
  o.horizon = 7;  // exact, about a second: long enough for the workers' progress reports (after 200 ms)
  o.mode = Mode::Tree;
  o.threads = 2;
  o.gradient = false;
  // the progress callback stands in for an allocation in the worker: it throws only off the caller's thread
  o.progress = [&](double, const std::string&) {
    if (std::this_thread::get_id() != caller) {
      thrown = true;
      throw std::bad_alloc();
    }
  };
  CHECK_THROWS_AS(evaluate(m, p, o), std::bad_alloc);
  CHECK(thrown);  // the exception came from a worker, so the test means what it says
  // and the next run is not left interrupted or broken
  o.progress = nullptr;
  o.horizon = 3;
  CHECK(evaluate(m, p, o).entropy.hi > 0);
}

TEST_CASE("a Ctrl-C between two engine calls stops the next one; a cancelled computation leaves no interrupt behind",
          "[reliability]") {
  Model m = load_model(model_path("memory2.json"));
  Policy p = load_policy(model_path("memory2-policy.json"), m);
  EngineOptions o;
  o.horizon = 3;
  o.gradient = false;
  for (Mode mode : {Mode::Merged, Mode::Bounds}) {
    o.mode = mode;
    o.arithmetic = mode == Mode::Bounds ? Arithmetic::Interval : Arithmetic::Exact;
    request_interrupt();  // as the signal handler does while the command does other work
    CHECK_THROWS_AS(evaluate(m, p, o), Interrupted);
    CHECK(interrupt_requested());  // the engine did not swallow it
    clear_interrupt();
    CHECK(evaluate(m, p, o).entropy.hi > 0);
  }
  // a cancellation is the computation's own: it stops this thread's checks only inside its scope
  std::atomic<bool> cancelled{true};
  {
    const CancelScope scope(cancelled);
    CHECK_THROWS_AS(throw_if_interrupted(), Interrupted);
    std::thread other([] { CHECK_FALSE(interrupt_requested()); });
    other.join();
  }
  CHECK_FALSE(interrupt_requested());
  CHECK_NOTHROW(throw_if_interrupted());
}

#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
#define APX_SANITIZED 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer) || __has_feature(thread_sanitizer)
#define APX_SANITIZED 1
#endif
#endif

TEST_CASE("the default memory budget is 60% of the process's address-space limit when that is lower", "[reliability]") {
#ifdef APX_SANITIZED
  WARN("not under a sanitizer: its shadow memory is far above any address-space limit");
  return;
#endif
  struct rlimit before {};
  REQUIRE(getrlimit(RLIMIT_AS, &before) == 0);
  const double unlimited = memory_available();
  struct rlimit tight = before;
  tight.rlim_cur = static_cast<rlim_t>(3) << 30;  // 3 GiB, below this machine's memory
  if (before.rlim_max != RLIM_INFINITY && before.rlim_max < tight.rlim_cur) tight.rlim_cur = before.rlim_max;
  REQUIRE(setrlimit(RLIMIT_AS, &tight) == 0);
  const double limited = memory_available(), budget = default_max_memory();
  REQUIRE(setrlimit(RLIMIT_AS, &before) == 0);
  CHECK(limited <= static_cast<double>(tight.rlim_cur));
  CHECK(limited <= unlimited);
  CHECK(budget == Approx(0.6 * limited));
}

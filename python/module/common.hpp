// The Python module's shared pieces: the GIL and Ctrl-C around long calls, progress callbacks,
// the shared option table's defaults and checks, and the small conversions every topic uses.
// Internal to python/module/.
#pragma once
#include <pybind11/functional.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <csignal>
#include <initializer_list>
#include <memory>
#include <mutex>
#include <optional>
#include <thread>
#include <nlohmann/json.hpp>

#include "apx/claims/check_values.hpp"
#include "apx/claims/claims.hpp"
#include "apx/engine/engine.hpp"
#include "apx/model/gridworld.hpp"
#include "apx/engine/optimum.hpp"
#include "apx/common/error.hpp"
#include "apx/model/importers.hpp"
#include "apx/common/json_input.hpp"
#include "apx/common/options.hpp"
#include "apx/runtime/run_control.hpp"
#include "apx/sampling/sampler.hpp"
#include "apx/sampling/training.hpp"

namespace py = pybind11;

namespace apx::python {
// Ctrl-C while the engine runs without the GIL: the engine polls the interrupt flag; Python's
// own handler is back in place (and KeyboardInterrupt raised) once the call returns.
inline void on_sigint(int) { request_interrupt(); }

struct SigintGuard {
  using Handler = void (*)(int);
  Handler previous = SIG_ERR;
  SigintGuard() {
    clear_interrupt();
    previous = std::signal(SIGINT, on_sigint);  // only the main thread gets signals in CPython
  }
  ~SigintGuard() {
    if (previous != SIG_ERR) std::signal(SIGINT, previous);
  }
};

// A long call without the GIL (other Python threads run) and with Ctrl-C reaching the engine.
template <class F>
auto without_gil(F&& f) {
  py::gil_scoped_release release;
  SigintGuard guard;
  return f();
}

// A Python progress callback for the engine: called with the GIL (from whichever thread reports);
// an exception in it stops the run (the interrupt flag) and is raised once the run returns.
struct PythonProgress {
  std::function<void(double, std::string)> callback;
  std::shared_ptr<py::error_already_set> failure = nullptr;
  std::shared_ptr<std::mutex> lock = std::make_shared<std::mutex>();
  ProgressFn fn() {
    if (!callback) return nullptr;
    return [this](double fraction, const std::string& stage) {
      std::lock_guard<std::mutex> hold(*lock);
      if (failure) return;
      py::gil_scoped_acquire acquire;
      try {
        callback(fraction, stage);
      } catch (py::error_already_set& e) {
        failure = std::make_shared<py::error_already_set>(std::move(e));
        request_interrupt();
      }
    };
  }
  // after the run: the callback's own exception rather than the interruption it caused
  template <class F>
  auto run(F&& f) {
    try {
      auto result = without_gil(std::forward<F>(f));
      if (failure) throw *failure;  // a run that finished before it saw the flag
      return result;
    } catch (const Interrupted&) {
      if (failure) throw *failure;
      throw;
    }
  }
};

// The shared option table (apx/common/options.hpp): the defaults the functions below declare, and the
// checks every call makes, the CLI's own.
inline std::string text_default(const char* command, const char* name) { return options::default_text(command, name); }
inline double number_default(const char* command, const char* name) { return options::default_number(command, name); }
inline long long int_default(const char* command, const char* name) { return static_cast<long long>(options::default_number(command, name)); }
inline void checked(const char* command, std::initializer_list<std::pair<const char*, std::string>> texts,
             std::initializer_list<std::pair<const char*, double>> numbers) {
  for (const auto& [name, v] : texts) options::check(command, name, v);
  for (const auto& [name, v] : numbers) options::check(command, name, v);
}

inline bool log2_of(const std::string& log_base) {
  if (log_base != "2" && log_base != "e")
    throw InputError("", "{log_base}", "unknown log base \"" + log_base + "\"", "use 2 or e");
  return log_base == "2";
}

inline py::dict enclosure_dict(const Enclosure& e) {
  py::dict d;
  d["lower"] = e.lower;
  d["upper"] = e.upper;
  return d;
}

inline py::dict record_dict(const TrainRecord& r) {
  py::dict d;
  d["iteration"] = r.iteration;
  d["entropy"] = r.entropy;
  d["entropy_se"] = r.entropy_se;
  d["gradient_norm"] = r.gradient_norm;
  d["seconds"] = r.seconds;
  return d;
}

inline Arithmetic arithmetic_of(const std::string& name) {
  if (name == "exact") return Arithmetic::Exact;
  if (name == "interval") return Arithmetic::Interval;
  if (name == "double") return Arithmetic::Double;
  throw InputError("", "{arithmetic}", "unknown arithmetic \"" + name + "\"", "use auto, exact, interval or double");
}
inline Mode mode_of(const std::string& name) {
  if (name == "auto") return Mode::Auto;
  if (name == "tree") return Mode::Tree;
  if (name == "merged") return Mode::Merged;
  if (name == "bounds") return Mode::Bounds;
  throw InputError("", "{mode}", "unknown mode \"" + name + "\"", "use auto, tree, merged or bounds");
}

// The binders, one per topic (python/module/*.cpp).
void bind_models(py::module_& mod);
void bind_builders(py::module_& mod);
void bind_exact(py::module_& mod);
void bind_checks(py::module_& mod);
void bind_optimum(py::module_& mod);
void bind_sampling(py::module_& mod);
void bind_verify(py::module_& mod);

}  // namespace apx::python

// The `apx._apx` extension (pybind11): the library's models, policies and engine for Python,
// bound by topic (python/module/*.cpp). The Python package (python/apx/) builds the user-facing
// objects on top: exact inputs as strings, enclosures with Fraction endpoints, NumPy arrays.
#include "apx/version.hpp"
#include "common.hpp"

using namespace apx;
using namespace apx::python;

PYBIND11_MODULE(_apx, mod) {
  mod.doc() = "apx's engine: certified H(S0|Y), its gradient and Hessian (use the apx package, not this module)";
  mod.attr("version") = apx::version();  // the VERSION file's (apx.__version__)
  // exceptions: the package maps them to its own classes
  static py::exception<InputError> input_error(mod, "InputError", PyExc_ValueError);
  static py::exception<WorkRefused> work_refused(mod, "WorkRefused", PyExc_RuntimeError);
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const InputError& e) {
      input_error(library_terms(e.raw()).c_str());
    } catch (const WorkRefused& e) {
      work_refused(library_terms(e.raw()).c_str());
    } catch (const Interrupted&) {
      PyErr_SetNone(PyExc_KeyboardInterrupt);
    }
  });

  // the shared option table, for the package's defaults and the test that compares it with the CLI
  mod.def("options", [] {
    py::list out;
    for (const options::Spec& s : options::table()) {
      py::dict d;
      d["command"] = s.command;
      d["name"] = s.name;
      d["kind"] = s.kind == options::Kind::Integer ? "integer" : s.kind == options::Kind::Number ? "number"
                  : s.kind == options::Kind::Choice ? "choice" : "flag";
      d["min"] = s.min, d["max"] = s.max, d["min_open"] = s.min_open, d["max_open"] = s.max_open;
      d["zero_means_none"] = s.zero_means_none;
      d["default"] = s.fallback;
      d["choices"] = s.choices;
      d["flag"] = s.cli_flag();
      d["range"] = s.range_text();
      out.append(d);
    }
    return out;
  });

  mod.def("check_option", [](const std::string& command, const std::string& name, double v) { options::check(command, name, v); });
  mod.def("check_option", [](const std::string& command, const std::string& name, const std::string& v) {
    options::check(command, name, v);
  });

  bind_models(mod);
  bind_builders(mod);
  bind_exact(mod);
  bind_checks(mod);
  bind_optimum(mod);
  bind_sampling(mod);
  bind_verify(mod);
}

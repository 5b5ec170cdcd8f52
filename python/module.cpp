// The `apx._apx` extension (pybind11): the library's models, policies and engine for Python.
// The Python package (python/apx/) builds the user-facing objects on top: exact inputs as
// strings, enclosures with Fraction endpoints, NumPy arrays.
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

#include "apx/check_values.hpp"
#include "apx/claims.hpp"
#include "apx/engine.hpp"
#include "apx/gridworld.hpp"
#include "apx/optimum.hpp"
#include "apx/error.hpp"
#include "apx/importers.hpp"
#include "apx/json_input.hpp"
#include "apx/options.hpp"
#include "apx/run_control.hpp"
#include "apx/sampler.hpp"
#include "apx/training.hpp"

namespace py = pybind11;
using namespace apx;

namespace {
// Ctrl-C while the engine runs without the GIL: the engine polls the interrupt flag; Python's
// own handler is back in place (and KeyboardInterrupt raised) once the call returns.
void on_sigint(int) { request_interrupt(); }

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

// The shared option table (apx/options.hpp): the defaults the functions below declare, and the
// checks every call makes, the CLI's own.
std::string text_default(const char* command, const char* name) { return options::default_text(command, name); }
double number_default(const char* command, const char* name) { return options::default_number(command, name); }
long long int_default(const char* command, const char* name) { return static_cast<long long>(options::default_number(command, name)); }
void checked(const char* command, std::initializer_list<std::pair<const char*, std::string>> texts,
             std::initializer_list<std::pair<const char*, double>> numbers) {
  for (const auto& [name, v] : texts) options::check(command, name, v);
  for (const auto& [name, v] : numbers) options::check(command, name, v);
}

bool log2_of(const std::string& log_base) {
  if (log_base != "2" && log_base != "e")
    throw InputError("", "{log_base}", "unknown log base \"" + log_base + "\"", "use 2 or e");
  return log_base == "2";
}

py::dict enclosure_dict(const Enclosure& e) {
  py::dict d;
  d["lower"] = e.lower;
  d["upper"] = e.upper;
  return d;
}

py::dict record_dict(const TrainRecord& r) {
  py::dict d;
  d["iteration"] = r.iteration;
  d["entropy"] = r.entropy;
  d["entropy_se"] = r.entropy_se;
  d["gradient_norm"] = r.gradient_norm;
  d["seconds"] = r.seconds;
  return d;
}

Arithmetic arithmetic_of(const std::string& name) {
  if (name == "exact") return Arithmetic::Exact;
  if (name == "interval") return Arithmetic::Interval;
  if (name == "double") return Arithmetic::Double;
  throw InputError("", "{arithmetic}", "unknown arithmetic \"" + name + "\"", "use auto, exact, interval or double");
}
Mode mode_of(const std::string& name) {
  if (name == "auto") return Mode::Auto;
  if (name == "tree") return Mode::Tree;
  if (name == "merged") return Mode::Merged;
  if (name == "bounds") return Mode::Bounds;
  throw InputError("", "{mode}", "unknown mode \"" + name + "\"", "use auto, tree, merged or bounds");
}
}  // namespace

PYBIND11_MODULE(_apx, mod) {
  mod.doc() = "apx's engine: certified H(S0|Y), its gradient and Hessian (use the apx package, not this module)";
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

  py::class_<Model>(mod, "Model")
      .def_property_readonly("states", [](const Model& m) { return m.states; })
      .def_property_readonly("observations", [](const Model& m) { return m.observations; })
      .def_property_readonly("actions", [](const Model& m) { return m.actions; })
      .def_property_readonly("action_dependent", &Model::action_dependent)
      .def("to_json", [](const Model& m) { return model_to_json(m).dump(); });
  mod.def("load_model", [](const std::string& file) { return load_model(file); });
  // JSON text whose numbers are strings (the package writes every number exactly)
  mod.def("model_from_json_text", [](const std::string& text, const std::string& where) {
    return model_from_json(parse_json_text(text, where), where);
  });

  py::class_<Policy>(mod, "Policy")
      .def_readonly("memory", &Policy::memory)
      .def_property_readonly("n_memory", &Policy::n_memory)
      .def_property_readonly("n_actions", [](const Policy& p) { return p.n_actions; })
      .def_property_readonly("n_obs", [](const Policy& p) { return p.n_obs; })
      .def_property_readonly("logits", [](const Policy& p) { return p.param == Parameterization::Logits; })
      .def("history", [](const Policy& p, int q) { return p.histories.at(static_cast<std::size_t>(q)); })
      .def("has_rational_probabilities", &Policy::has_rational_probabilities)
      .def("to_json", [](const Policy& p, const Model& m) { return policy_to_json(p, m).dump(); });
  mod.def("load_policy", [](const std::string& file, const Model& m) { return load_policy(file, m); });
  mod.def("policy_from_json_text", [](const std::string& text, const std::string& where, const Model& m) {
    return policy_from_json(parse_json_text(text, where), where, m);
  });
  // the memory states of memory K, in apx's order: each as its list of observation indices
  mod.def("memory_states", [](const Model& m, int memory) { return empty_policy(m, memory).histories; });

  mod.def("simplest_rational_within", [](const std::string& x, const std::string& tol) {
    auto a = parse_rational(x), b = parse_rational(tol);
    if (!a || !b || *b < 0) throw InputError("", "{rationalize}", "not a number or a negative tolerance", "give tol >= 0");
    return simplest_rational_within(*a, *b).str();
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

  mod.def(
      "exact",
      [](const Model& m, const Policy& p, int horizon, const std::string& arithmetic, const std::string& mode,
         bool gradient, bool hessian, int threads, int precision, const std::string& log_base, double max_work,
         double max_seconds, double width, const std::function<void(double, std::string)>& progress) {
        checked("exact", {{"arithmetic", arithmetic}, {"mode", mode}, {"log_base", log_base}},
                {{"threads", threads}, {"max_work", max_work}, {"max_seconds", max_seconds}, {"width", width}});
        PythonProgress reporter{progress};
        EngineOptions o;
        o.progress = reporter.fn();
        o.horizon = horizon;
        o.mode = mode_of(mode);
        o.gradient = gradient;
        o.hessian = hessian;
        o.threads = threads > 0 ? threads : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
        o.precision_bits = precision > 0 ? precision : 128;
        o.log2 = log2_of(log_base);
        o.max_work = max_work;
        o.max_seconds = max_seconds;
        if (horizon < 0) throw InputError("", "{horizon}", "must be >= 0", "give a horizon T >= 0");
        // apx exact's own choices (engine.hpp: evaluate_auto), so that the numbers are the CLI's
        AutoRequest request;
        request.auto_arithmetic = arithmetic == "auto";
        if (!request.auto_arithmetic) o.arithmetic = arithmetic_of(arithmetic);
        request.width = width;
        request.given_precision = precision > 0 ? precision : 0;
        AutoRun run = reporter.run([&] { return evaluate_auto(m, p, o, request); });
        const EngineResult& r = run.result;
        py::dict d;
        d["arithmetic"] = r.arithmetic;
        d["mode"] = r.mode;
        d["log_base"] = r.log_base;
        d["horizon"] = r.horizon;
        d["precision_bits"] = r.precision_bits;
        d["sequences"] = r.sequences;
        d["seconds"] = r.seconds;
        d["entropy"] = enclosure_dict(r.entropy);
        py::list g, h;
        for (const auto& e : r.gradient) g.append(enclosure_dict(e));
        for (const auto& e : r.hessian) h.append(enclosure_dict(e));
        d["gradient"] = g;
        d["hessian"] = h;
        py::list notes;
        for (const auto& n : run.notes) notes.append(library_terms(n));
        d["notes"] = notes;
        if (run.choice.chosen) {
          py::dict c;
          c["first_pass_width"] = run.choice.first_width;
          c["runs"] = run.choice.runs;
          c["working_bits"] = r.working_bits;
          d["precision_choice"] = c;
        }
        return d;
      },
      py::arg("model"), py::arg("policy"), py::arg("horizon"), py::arg("arithmetic") = text_default("exact", "arithmetic"),
      py::arg("mode") = text_default("exact", "mode"), py::arg("gradient") = true, py::arg("hessian") = false,
      py::arg("threads") = int_default("exact", "threads"), py::arg("precision") = 0,
      py::arg("log_base") = text_default("exact", "log_base"), py::arg("max_work") = number_default("exact", "max_work"),
      py::arg("max_seconds") = number_default("exact", "max_seconds"), py::arg("width") = number_default("exact", "width"),
      py::arg("progress") = nullptr);

  mod.def(
      "optimize",
      [](const Model& m, int horizon, const std::string& arithmetic, int precision, double max_beliefs, int threads,
         const std::string& log_base, double max_seconds, const std::function<void(double, std::string)>& progress) {
        checked("optimize", {{"arithmetic", arithmetic}, {"log_base", log_base}},
                {{"max_beliefs", max_beliefs}, {"threads", threads}, {"max_seconds", max_seconds}});
        PythonProgress reporter{progress};
        OptimumOptions o;
        o.progress = reporter.fn();
        o.horizon = horizon;
        o.precision_bits = precision;
        o.max_beliefs = max_beliefs;
        o.max_seconds = max_seconds;
        o.threads = threads;
        o.log2 = log2_of(log_base);
        if (horizon < 0) throw InputError("", "{horizon}", "must be >= 0", "give a horizon T >= 0");
        // apx optimize's own choice (optimize_auto), so that the numbers are the CLI's
        OptimumRequest request;
        request.auto_arithmetic = arithmetic == "auto";
        if (!request.auto_arithmetic) o.arithmetic = arithmetic_of(arithmetic);
        std::vector<std::string> notes;
        request.on_note = [&](const std::string& n) { notes.push_back(library_terms(n)); };
        OptimumResult r = reporter.run([&] { return optimize_auto(m, o, request); });
        py::dict d;
        d["arithmetic"] = r.arithmetic;
        d["optimum"] = enclosure_dict(r.optimum);
        d["beliefs_per_step"] = r.beliefs_per_step;
        d["seconds"] = r.seconds;
        d["ties"] = r.ties;
        d["table"] = optimal_policy_table(r, m).dump();
        d["notes"] = notes;
        return d;
      },
      py::arg("model"), py::arg("horizon"), py::arg("arithmetic") = text_default("optimize", "arithmetic"),
      py::arg("precision") = 128, py::arg("max_beliefs") = number_default("optimize", "max_beliefs"),
      py::arg("threads") = int_default("optimize", "threads"), py::arg("log_base") = text_default("optimize", "log_base"),
      py::arg("max_seconds") = number_default("optimize", "max_seconds"), py::arg("progress") = nullptr);

  mod.def(
      "sample",
      [](const Model& m, const Policy& p, int horizon, int samples, std::uint64_t seed, int threads, bool gradient,
         const std::string& log_base) {
        checked("sample", {{"log_base", log_base}},
                {{"samples", samples}, {"seed", static_cast<double>(seed)}, {"threads", threads}});
        SamplerOptions o;
        o.horizon = horizon;
        o.samples = samples;
        o.seed = seed;
        o.threads = threads;
        o.gradient = gradient;
        o.log2 = log2_of(log_base);
        SampledEstimate e = without_gil([&] { return sample_estimate(m, p, o); });
        py::dict d;
        d["samples"] = e.samples;
        d["entropy"] = e.entropy;
        d["entropy_se"] = e.entropy_se;
        d["gradient"] = e.gradient;
        d["gradient_se"] = e.gradient_se;
        return d;
      },
      py::arg("model"), py::arg("policy"), py::arg("horizon"), py::arg("samples") = int_default("sample", "samples"),
      py::arg("seed") = int_default("sample", "seed"), py::arg("threads") = int_default("sample", "threads"),
      py::arg("gradient") = true, py::arg("log_base") = text_default("sample", "log_base"));

  // train: theta in and out as lists of doubles; on_iteration(record dict) with the GIL held
  mod.def(
      "train",
      [](const Model& m, const Policy& structure, std::vector<double> theta, int horizon, int samples, int iterations,
         double step, std::uint64_t seed, int threads, const std::string& gradient, const std::string& log_base,
         const std::function<void(py::dict)>& on_iteration) {
        checked("train", {{"gradient", gradient}, {"log_base", log_base}},
                {{"samples", samples}, {"iterations", iterations}, {"step", step}, {"seed", static_cast<double>(seed)},
                 {"threads", threads}});
        TrainOptions o;
        o.horizon = horizon;
        o.samples = samples;
        o.iterations = iterations;
        o.step = step;
        o.seed = seed;
        o.threads = threads;
        o.log2 = log2_of(log_base);
        o.gradient = gradient == "exact" ? GradientSource::Exact : GradientSource::Sampled;
        if (static_cast<int>(theta.size()) != structure.n_params())
          throw InputError("", "{init}", "the initial logits have " + std::to_string(theta.size()) + " entries, the policy " +
                                             std::to_string(structure.n_params()), "give memory states x actions logits");
        std::vector<TrainRecord> records = without_gil([&] {
          return train_policy(m, structure, theta, o, [&](const TrainRecord& r) {
            if (!on_iteration) return;
            py::gil_scoped_acquire acquire;
            on_iteration(record_dict(r));  // a Python exception here propagates (error_already_set)
          });
        });
        py::list log;
        for (const auto& r : records) log.append(record_dict(r));
        return py::make_tuple(theta, log, logits_policy(structure, theta));
      },
      py::arg("model"), py::arg("structure"), py::arg("theta"), py::arg("horizon"),
      py::arg("samples") = int_default("train", "samples"), py::arg("iterations") = int_default("train", "iterations"),
      py::arg("step") = number_default("train", "step"), py::arg("seed") = int_default("train", "seed"),
      py::arg("threads") = int_default("train", "threads"), py::arg("gradient") = text_default("train", "gradient"),
      py::arg("log_base") = text_default("train", "log_base"), py::arg("on_iteration") = nullptr);
  mod.def("initial_logits_uniform01", &initial_logits_uniform01);
  mod.def("zero_logits_policy", [](const Model& m, int memory) { return zero_logits_policy(m, memory); });

  mod.def(
      "verify",
      [](const std::vector<std::string>& ids, const std::string& models, std::uint64_t seed, int cases, int general_cases,
         int max_horizon, bool paper, bool general) {
        checked("verify", {}, {{"seed", static_cast<double>(seed)}, {"cases", cases}, {"general_cases", general_cases},
                               {"max_horizon", max_horizon}});
        CatalogueOptions o;
        o.ids = ids;
        o.models_dir = models;
        o.seed = seed;
        o.cases = cases;
        o.general_cases = general_cases;
        o.max_horizon = max_horizon;
        o.paper = paper;
        o.general = general;
        std::vector<CatalogueEntry> entries = without_gil([&] { return run_catalogue(o); });
        py::list out;
        for (const auto& e : entries) {
          const ClaimResult& r = e.result;
          py::dict d;
          d["id"] = r.id;
          d["class"] = class_name(r.general);
          d["statement"] = r.statement;
          d["equation"] = e.equation;
          d["verdict"] = verdict_name(r.verdict);
          d["arithmetic"] = r.arithmetic;
          d["cases"] = r.cases;
          d["comparisons"] = r.comparisons;
          d["deviation"] = py::make_tuple(r.deviation_lower, r.deviation_upper);
          d["counterexample"] = r.counterexample.dump();
          d["evidence"] = r.evidence;
          out.append(d);
        }
        return out;
      },
      py::arg("ids"), py::arg("models"), py::arg("seed"), py::arg("cases"), py::arg("general_cases"),
      py::arg("max_horizon"), py::arg("paper"), py::arg("general"));

  // check_values: the values document as JSON text (numbers as exact strings), or read from a file
  mod.def(
      "check_values",
      [](const Model& m, const Policy& p, int horizon, const std::string& text, const std::string& where, bool is_file,
         double tolerance, const std::vector<std::string>& require, const std::string& log_base, int threads) {
        if (horizon < 0) throw InputError("", "{horizon}", "must be >= 0", "give a horizon T >= 0");
        checked("check-values", {{"log_base", log_base}}, {{"tolerance", tolerance}});
        CheckValuesOptions o;
        o.horizon = horizon;
        o.log2 = log2_of(log_base);
        o.tolerance = tolerance;
        o.require = require;
        o.threads = threads;
        nlohmann::json doc = is_file ? read_json_file(where) : parse_json_text(text, where);
        ValuesCheck c = without_gil([&] { return check_values(m, p, doc, where, o); });
        py::dict d;
        d["arithmetic"] = c.result.arithmetic;
        d["precision_bits"] = c.result.precision_bits;
        d["pass"] = c.pass;
        py::list rows;
        for (const auto& v : c.values) {
          py::dict r;
          r["name"] = v.name;
          r["text"] = v.text;
          r["value"] = v.value.str();
          r["enclosure"] = enclosure_dict(v.enclosure);
          r["error"] = v.error.str();
          r["ulps"] = v.ulps;
          r["outside"] = v.outside;
          rows.append(r);
        }
        d["values"] = rows;
        return d;
      },
      py::arg("model"), py::arg("policy"), py::arg("horizon"), py::arg("text"), py::arg("where"), py::arg("is_file"),
      py::arg("tolerance"), py::arg("require"), py::arg("log_base"), py::arg("threads"));

  // P(y) and P(s0 | y) for every y with P(y) > 0, exactly (rational-probability policies)
  mod.def("posterior_table", [](const Model& m, const Policy& p, int horizon, double max_rows) {
    if (horizon < 0) throw InputError("", "{horizon}", "must be >= 0", "give a horizon T >= 0");
    auto rows = without_gil([&] { return posterior_table(m, p, horizon, static_cast<std::size_t>(max_rows)); });
    py::list out;
    for (const auto& r : rows) {
      py::list post;
      for (const auto& x : r.posterior) post.append(x.str());
      out.append(py::make_tuple(r.actions, r.observations, r.probability.str(), post));
    }
    return out;
  });
  mod.def("initial_support", [](const Model& m) { return m.initial_support; });

  // the grid world of a spec: every option not given (None) keeps GridWorldSpec's default (the paper's)
  using CellPair = std::pair<int, int>;
  mod.def(
      "gridworld",
      [](std::optional<int> rows, std::optional<int> cols, std::optional<std::vector<CellPair>> obstacles,
         std::optional<std::vector<std::pair<CellPair, std::string>>> starts, std::optional<std::vector<CellPair>> goals,
         std::optional<std::vector<std::vector<CellPair>>> sensors, std::optional<std::string> slip,
         std::optional<std::string> detection, std::optional<double> temperature, std::optional<double> discount,
         std::optional<double> stop, std::optional<std::vector<CellPair>> sweep_order, const std::string& softmax_q,
         bool uniform_start, bool robot_lag) {
        auto cells = [](const std::vector<CellPair>& v) {
          std::vector<Cell> out;
          for (const auto& [i, j] : v) out.push_back(Cell{i, j});
          return out;
        };
        auto exact = [](const std::string& text, const std::string& option) {
          auto q = parse_rational(text);
          if (!q) throw InputError("", "{" + option + "}", "\"" + text + "\" is not an exact rational", "write e.g. 1/10");
          return *q;
        };
        GridWorldSpec s;
        if (rows) s.rows = *rows;
        if (cols) s.cols = *cols;
        if (obstacles) s.obstacles = cells(*obstacles);
        if (starts) {
          s.starts.clear();
          for (const auto& [c, prior] : *starts) s.starts.emplace_back(Cell{c.first, c.second}, exact(prior, "starts"));
        }
        if (goals) s.goals = cells(*goals);
        if (sensors) {
          s.sensors.clear();
          for (const auto& k : *sensors) s.sensors.push_back(cells(k));
        }
        if (slip) s.slip = exact(*slip, "slip");
        if (detection) s.detection = exact(*detection, "detection");
        if (temperature) s.temperature = *temperature;
        if (discount) s.discount = *discount;
        if (stop) s.stop = *stop;
        if (sweep_order) s.sweep_order = cells(*sweep_order);
        if (softmax_q != "final-v" && softmax_q != "last-sweep")
          throw InputError("", "{softmax_q}", "unknown \"" + softmax_q + "\"", "use final-v (the published code) or last-sweep");
        s.softmax_q = softmax_q == "last-sweep" ? GridWorldSpec::SoftmaxQ::kLastSweep : GridWorldSpec::SoftmaxQ::kFinalV;
        s.uniform_start = uniform_start;
        s.robot_lag = robot_lag;
        GridWorld g = build_gridworld(s);
        return py::make_tuple(g.model, g.sweeps);
      },
      py::arg("rows"), py::arg("cols"), py::arg("obstacles"), py::arg("starts"), py::arg("goals"), py::arg("sensors"),
      py::arg("slip"), py::arg("detection"), py::arg("temperature"), py::arg("discount"), py::arg("stop"),
      py::arg("sweep_order"), py::arg("softmax_q"), py::arg("uniform_start"), py::arg("robot_lag"));

  // the importers, with apx import's options
  auto import_with = [](Model (*read)(const std::string&, const ImportOptions&, ImportReport&)) {
    return [read](const std::string& file, const std::string& rationalize, bool normalize) {
      ImportOptions o;
      if (!rationalize.empty()) {
        options::check("import", "rationalize", rationalize);  // the CLI's range: [0, 1)
        o.rationalize = *parse_rational(rationalize);
      }
      o.normalize = normalize;
      ImportReport r;
      return read(file, o, r);
    };
  };
  mod.def("import_pomdp", import_with(&import_cassandra));
  mod.def("import_drn", import_with(&import_drn));
}

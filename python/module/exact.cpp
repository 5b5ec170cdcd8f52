// apx.exact: the engine's H, gradient and Hessian with apx exact's own choices.
#include "common.hpp"

namespace apx::python {
namespace {
// An imported model's file horizon beside apx's (model.hpp's file_horizon_json), as a dict:
// horizon (math.inf at the infinite one), whole_file_steps, text.
py::dict file_horizon_dict(const Model& m, int horizon) {
  const nlohmann::json f = file_horizon_json(m, horizon);
  py::dict d;
  d["horizon"] = f["horizon"].is_string() ? py::object(py::float_(INFINITY)) : py::object(py::int_(f["horizon"].get<int>()));
  d["whole_file_steps"] = f["whole_file_steps"].get<bool>();
  d["text"] = f["text"].get<std::string>();
  return d;
}
}  // namespace

void bind_exact(py::module_& mod) {
  mod.def(
      "exact",
      [](const Model& m, const Policy& p, int horizon, const std::string& arithmetic, const std::string& mode,
         bool gradient, bool hessian, int threads, int precision, const std::string& log_base, double max_work,
         double max_seconds, double width, double gap, const std::function<void(double, std::string)>& progress) {
        checked("exact", {{"arithmetic", arithmetic}, {"mode", mode}, {"log_base", log_base}},
                {{"threads", threads}, {"max_work", max_work}, {"max_seconds", max_seconds}, {"width", width}, {"gap", gap}});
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
        o.gap = gap;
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
        if (m.file_first_observe_step >= 0) d["file_horizon"] = file_horizon_dict(m, r.horizon);
        if (r.frontier.used) {  // bounds past the horizon that fits (BoundsOptions::frontier)
          const FrontierReport& f = r.frontier;
          py::dict b;
          b["gap"] = r.entropy.width();
          b["depth"] = f.depth;
          b["reached_horizon"] = f.reached;
          b["cut_mass"] = f.cut_mass;
          b["unexpanded_nodes"] = f.unexpanded;
          b["future_classes"] = f.classes;
          b["stopped_by"] = f.stopped;
          b["level_lower"] = f.level_lower;
          b["level_upper"] = f.level_upper;
          d["horizon_bounds"] = b;
        }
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
      py::arg("gap") = number_default("exact", "gap"), py::arg("progress") = nullptr);
  mod.attr("infinite_horizon") = kInfiniteHorizon;
}

}  // namespace apx::python

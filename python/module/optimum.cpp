// apx.optimize: the best policy of all, with apx optimize's own choice.
#include "common.hpp"

namespace apx::python {

void bind_optimum(py::module_& mod) {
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
        for (const std::string& n : r.notes) notes.push_back(library_terms(n));
        d["notes"] = notes;
        d["bounded_from"] = r.bounded_from;
        return d;
      },
      py::arg("model"), py::arg("horizon"), py::arg("arithmetic") = text_default("optimize", "arithmetic"),
      py::arg("precision") = 128, py::arg("max_beliefs") = number_default("optimize", "max_beliefs"),
      py::arg("threads") = int_default("optimize", "threads"), py::arg("log_base") = text_default("optimize", "log_base"),
      py::arg("max_seconds") = number_default("optimize", "max_seconds"), py::arg("progress") = nullptr);
}

}  // namespace apx::python

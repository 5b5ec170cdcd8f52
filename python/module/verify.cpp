// apx.verify: the claim catalogue's run.
#include "common.hpp"

namespace apx::python {

void bind_verify(py::module_& mod) {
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
}

}  // namespace apx::python

// Checks against the engine: another implementation's values, the exact posterior table.
#include "common.hpp"

namespace apx::python {

void bind_checks(py::module_& mod) {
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
}

}  // namespace apx::python

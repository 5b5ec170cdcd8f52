// Models and policies for Python: their objects, loaders and memory states; the grid world and the importers.
#include "common.hpp"

namespace apx::python {

void bind_models(py::module_& mod) {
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
  mod.def("initial_support", [](const Model& m) { return m.initial_support; });
}

void bind_builders(py::module_& mod) {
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
        s.softmax_q = softmax_q_of(softmax_q);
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

}  // namespace apx::python

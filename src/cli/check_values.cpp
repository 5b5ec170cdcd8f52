// `apx check-values MODEL POLICY --horizon T --values FILE`: another implementation's H,
// gradient (and Hessian), in floating point, against apx's certified enclosures.
#include <algorithm>
#include <cmath>
#include <iomanip>
#include <iostream>
#include <sstream>

#include "apx/claims/check_values.hpp"
#include "apx/common/json_input.hpp"
#include "cli.hpp"

namespace apx::cli {

namespace {
// The checked values, worst first, as JSON or a table.
void print_checked(const std::vector<CheckedValue>& out, const EngineResult& r, double tolerance, bool json, bool fail) {
  if (json) {
    nlohmann::json j = {{"arithmetic", r.arithmetic}, {"tolerance", tolerance}, {"pass", !fail}, {"values", nlohmann::json::array()}};
    for (const auto& c : out)
      j["values"].push_back({{"name", c.name},
                             {"value", to_display(c.value)},
                             {"lower", c.enclosure.lower},
                             {"upper", c.enclosure.upper},
                             {"abs_error", c.error.convert_to<double>()},
                             {"ulps", c.ulps}});
    std::cout << j.dump(1) << "\n";
  } else {
    // Every column as wide as its widest entry, two spaces apart.
    auto num = [](double x) {
      std::ostringstream o;
      o << std::setprecision(6) << x;
      return o.str();
    };
    std::size_t wn = 8, wv = 5, we = 9;
    for (const auto& c : out) {
      wn = std::max(wn, c.name.size());
      wv = std::max(wv, c.text.size());
      we = std::max(we, num(c.error.convert_to<double>()).size());
    }
    std::cout << "apx enclosures: " << describe_arithmetic(r) << "\n"
              << "values as the file writes them; errors are distances to the certified enclosure, worst first; "
                 "tolerance "
              << tolerance << "\n\n"
              << std::left << std::setw(static_cast<int>(wn + 2)) << "quantity" << std::setw(static_cast<int>(wv + 2))
              << "value" << std::setw(static_cast<int>(we + 2)) << "abs error" << "ulps\n";
    for (const auto& c : out)
      std::cout << std::setw(static_cast<int>(wn + 2)) << c.name << std::setw(static_cast<int>(wv + 2)) << c.text
                << std::setw(static_cast<int>(we + 2)) << num(c.error.convert_to<double>()) << num(c.ulps)
                << (c.outside ? "   OUTSIDE" : "") << "\n";
    std::cout << "\n" << (fail ? "FAIL" : "PASS") << ": " << out.size() << " numbers checked\n";
  }
}
}  // namespace

void add_check_values(CLI::App& app) {
  struct Args {
    std::string model, policy, values, horizon, log_base;  // log_base, tolerance: table options
    std::vector<std::string> require;
    double tolerance;
    bool json = false;
  };
  auto args = std::make_shared<Args>();
  auto* cmd = app.add_subcommand("check-values",
                                 "compare another implementation's H, gradient and Hessian with apx's certified values");
  add_model_argument(cmd, args->model);
  add_policy_argument(cmd, args->policy)->required();
  add_horizon_option(cmd, args->horizon);
  cmd->add_option("--values", args->values,
                  "JSON: {\"entropy\": x, \"gradient\": [{\"history\", \"action\", \"value\"}], \"hessian\": "
                  "[{\"row\", \"col\", \"value\"}]}")
      ->required();
  cmd->add_option("--require", args->require,
                  "parts the file must contain besides entropy: gradient, hessian (comma-separated); without it a "
                  "missing part is simply not checked")
      ->delimiter(',')
      ->check(CLI::IsMember({"gradient", "hessian"}));
  add_table_option(cmd, "check-values", "tolerance", args->tolerance);
  add_log_base_option(cmd, args->log_base, "of the values");
  add_json_flag(cmd, args->json, "print JSON");
  cmd->callback([args] {
    Model m = load_model(args->model);
    Policy p = load_policy(args->policy, m);
    CheckValuesOptions o;
    o.horizon = parse_horizon(args->horizon);
    note_file_horizon(m, o.horizon);
    o.log2 = args->log_base == "2";
    o.tolerance = args->tolerance;
    o.require = args->require;
    ValuesCheck c = check_values(m, p, read_json_file(args->values), args->values, o);
    print_checked(c.values, c.result, args->tolerance, args->json, !c.pass);
    throw CLI::RuntimeError(c.pass ? 0 : 1);
  });
}

}  // namespace apx::cli

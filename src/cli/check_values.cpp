// `apx check-values MODEL POLICY --horizon T --values FILE`: another implementation's H,
// gradient (and Hessian), in floating point, against apx's certified enclosures.
#include <algorithm>
#include <cmath>
#include <iomanip>
#include <iostream>
#include <map>
#include <sstream>

#include "apx/error.hpp"
#include "apx/json_input.hpp"
#include "cli.hpp"

namespace apx::cli {

namespace {
struct Checked {
  std::string name;
  std::string text;  // the value as the file writes it
  Rational value;
  Enclosure enclosure;
  Rational error;  // distance from the value to the enclosure (0 inside)
  double ulps;     // the error in units in the last place of the value as a double
};

Rational distance(const Rational& v, const Enclosure& e) {
  Rational lo = *parse_rational(e.lower), hi = *parse_rational(e.upper);
  if (v < lo) return lo - v;
  if (v > hi) return v - hi;
  return 0;
}

double ulps_of(const Rational& error, const Rational& value) {
  double v = std::abs(value.convert_to<double>());
  double ulp = v > 0 ? std::nextafter(v, INFINITY) - v : std::numeric_limits<double>::denorm_min();
  return error.convert_to<double>() / ulp;
}

std::string key_of(const nlohmann::json& history, const std::string& action) {
  std::string k = "[";
  for (std::size_t i = 0; i < history.size(); ++i) k += (i ? "," : "") + literal_text(history[i]);
  return k + "] " + action;
}
// The checked values, worst first, as JSON or a table.
void print_checked(const std::vector<Checked>& out, const EngineResult& r, double tolerance, const Rational& tol, bool json,
                   bool fail) {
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
                << (c.error > tol ? "   OUTSIDE" : "") << "\n";
    std::cout << "\n" << (fail ? "FAIL" : "PASS") << ": " << out.size() << " numbers checked\n";
  }
}
}  // namespace

void add_check_values(CLI::App& app) {
  struct Args {
    std::string model, policy, values, horizon, log_base = "2";
    std::vector<std::string> require;
    double tolerance = 1e-12;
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
  cmd->add_option("--tolerance", args->tolerance, "largest absolute error accepted (default 1e-12)")->check(positive_finite());
  add_log_base_option(cmd, args->log_base, "of the values");
  add_json_flag(cmd, args->json, "print JSON");
  cmd->callback([args] {
    Model m = load_model(args->model);
    Policy p = load_policy(args->policy, m);
    nlohmann::json v = read_json_file(args->values);
    const std::string& f = args->values;
    if (!v.is_object() || !v.contains("entropy")) throw InputError(f, "/entropy", "missing \"entropy\"", "give the value of H");
    // A typo must not pass as "nothing to check": every key is one apx reads.
    auto only_keys = [&](const nlohmann::json& obj, const std::string& path, const std::vector<std::string>& allowed) {
      for (const auto& [key, value] : obj.items()) {
        (void)value;
        if (std::find(allowed.begin(), allowed.end(), key) == allowed.end())
          throw InputError(f, json_child(path, key), "unknown key \"" + key + "\"",
                           "the keys here are " + CLI::detail::join(allowed, ", "));
      }
    };
    only_keys(v, "", {"entropy", "gradient", "hessian"});
    for (const auto& part : args->require)
      if (!v.contains(part))
        throw InputError(f, "/" + part, "missing, and --require " + part + " asks for it", "add the \"" + part + "\" array");
    const bool want_hessian = v.contains("hessian");
    EngineOptions o = certified_options(p, args->horizon, args->log_base);
    o.hessian = want_hessian;
    EngineResult r = evaluate(m, p, o);
    std::map<std::string, int> index;
    for (int i = 0; i < p.n_params(); ++i) index[p.history_label(i / m.n_actions(), m) + " " + m.actions[i % m.n_actions()]] = i;
    auto param = [&](const nlohmann::json& e, const std::string& path) {
      if (!e.is_object() || !e.contains("history") || !e.at("history").is_array() || !e.contains("action"))
        throw InputError(f, path, "needs \"history\" (an array) and \"action\"");
      only_keys(e, path, {"history", "action", "value"});
      const std::string action = literal_text(e.at("action"));
      auto it = index.find(key_of(e.at("history"), action));
      if (it == index.end()) {
        std::string memory;
        for (int q = 0; q < p.n_memory() && q < 12; ++q) memory += (q ? " " : "") + p.history_label(q, m);
        if (p.n_memory() > 12) memory += " ... (" + std::to_string(p.n_memory()) + " in all)";
        std::string history = key_of(e.at("history"), "");
        history.pop_back();  // key_of ends "[...] " + action
        throw InputError(f, path, "no memory state " + history + " with action " + action + " in the policy",
                         "memory states (histories): " + memory + "; actions: " + CLI::detail::join(m.actions, ", "));
      }
      return it->second;
    };
    // Each quantity once: a duplicate would be checked twice and count twice in "numbers checked".
    std::map<std::string, std::string> seen;
    auto once = [&](const std::string& quantity, const std::string& path) {
      auto [it, fresh] = seen.emplace(quantity, path);
      if (!fresh) throw InputError(f, path, "gives " + quantity + " again (first at " + it->second + ")", "give each value once");
    };
    auto label = [&](int k) { return p.history_label(k / m.n_actions(), m) + " " + m.actions[k % m.n_actions()]; };
    std::vector<Checked> out;
    auto add = [&](const std::string& name, const nlohmann::json& value, const std::string& path, const Enclosure& e) {
      Rational x = rational_at(value, f, path);
      Rational err = distance(x, e);
      out.push_back({name, literal_text(value), x, e, err, ulps_of(err, x)});
    };
    add("H", v.at("entropy"), "/entropy", r.entropy);
    if (v.contains("gradient")) {
      const auto& g = v.at("gradient");
      if (!g.is_array()) throw InputError(f, "/gradient", "must be an array");
      for (std::size_t i = 0; i < g.size(); ++i) {
        std::string path = json_child("/gradient", i);
        int k = param(g[i], path);
        if (!g[i].contains("value")) throw InputError(f, path, "missing \"value\"");
        once("dH/dtheta " + label(k), path);
        add("dH/dtheta " + label(k), g[i].at("value"), json_child(path, "value"), r.gradient[k]);
      }
    }
    if (want_hessian) {
      const auto& h = v.at("hessian");
      if (!h.is_array()) throw InputError(f, "/hessian", "must be an array");
      const int D = p.n_params();
      for (std::size_t i = 0; i < h.size(); ++i) {
        std::string path = json_child("/hessian", i);
        if (!h[i].is_object() || !h[i].contains("row") || !h[i].contains("col") || !h[i].contains("value"))
          throw InputError(f, path, "needs \"row\", \"col\" and \"value\"");
        only_keys(h[i], path, {"row", "col", "value"});
        auto entry = [&](const char* key) {
          const nlohmann::json& e = h[i].at(key);
          if (!e.is_object() || !e.contains("history") || !e.contains("action"))
            throw InputError(f, json_child(path, key), "needs \"history\" and \"action\"");
          only_keys(e, json_child(path, key), {"history", "action"});
          return param(e, json_child(path, key));
        };
        int a = entry("row"), b = entry("col");
        const std::string name = "d2H/dtheta " + label(a) + " dtheta " + label(b);
        once(name, path);
        add(name, h[i].at("value"), json_child(path, "value"), r.hessian[static_cast<std::size_t>(a) * D + b]);
      }
    }
    std::stable_sort(out.begin(), out.end(), [](const Checked& x, const Checked& y) { return x.error > y.error; });
    const Rational tol = *parse_rational([&] {
      std::ostringstream s;
      s << std::setprecision(17) << args->tolerance;
      return s.str();
    }());
    bool fail = false;
    for (const auto& c : out) fail = fail || c.error > tol;
    print_checked(out, r, args->tolerance, tol, args->json, fail);
    throw CLI::RuntimeError(fail ? 1 : 0);
  });
}

}  // namespace apx::cli

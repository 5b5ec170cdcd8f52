// check_values: another implementation's numbers against apx's enclosures (check_values.hpp).
#include "apx/claims/check_values.hpp"

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <limits>
#include <map>
#include <sstream>

#include "apx/common/error.hpp"
#include "apx/common/json_input.hpp"

namespace apx {

namespace {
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

std::string joined(const std::vector<std::string>& items) {
  std::string s;
  for (const auto& x : items) s += (s.empty() ? "" : ", ") + x;
  return s;
}

std::string key_of(const nlohmann::json& history, const std::string& action) {
  std::string k = "[";
  for (std::size_t i = 0; i < history.size(); ++i) k += (i ? "," : "") + literal_text(history[i]);
  return k + "] " + action;
}
}  // namespace

namespace {
void only_keys(const nlohmann::json& obj, const std::string& f, const std::string& path, const std::vector<std::string>& allowed) {
  for (const auto& item : obj.items())
    if (std::find(allowed.begin(), allowed.end(), item.key()) == allowed.end())
      throw InputError(f, json_child(path, item.key()), "unknown key \"" + item.key() + "\"", "the keys here are " + joined(allowed));
}

// The values document read against the run: each value's parameter found in the policy, each
// quantity given once, each value's distance from its enclosure.
class ValuesReader {
 public:
  ValuesReader(const Model& m, const Policy& p, const std::string& f, double tolerance, ValuesCheck& out)
      : m_(m), p_(p), f_(f), out_(out) {
    for (int i = 0; i < p.n_params(); ++i) index_[label(i)] = i;
    std::ostringstream s;
    s << std::setprecision(17) << tolerance;
    tol_ = *parse_rational(s.str());
  }

  std::string label(int k) const { return p_.history_label(k / m_.n_actions(), m_) + " " + m_.actions[k % m_.n_actions()]; }

  void add(const std::string& name, const nlohmann::json& value, const std::string& path, const Enclosure& e) {
    Rational x = rational_at(value, f_, path);
    Rational err = distance(x, e);
    out_.values.push_back({name, literal_text(value), x, e, err, ulps_of(err, x), err > tol_});
  }

  void gradient(const nlohmann::json& g, const EngineResult& r) {
    if (!g.is_array()) throw InputError(f_, "/gradient", "must be an array");
    for (std::size_t i = 0; i < g.size(); ++i) {
      std::string path = json_child("/gradient", i);
      int k = param(g[i], path);
      if (!g[i].contains("value")) throw InputError(f_, path, "missing \"value\"");
      once("dH/dtheta " + label(k), path);
      add("dH/dtheta " + label(k), g[i].at("value"), json_child(path, "value"), r.gradient[static_cast<std::size_t>(k)]);
    }
  }

  void hessian(const nlohmann::json& h, const EngineResult& r) {
    if (!h.is_array()) throw InputError(f_, "/hessian", "must be an array");
    const std::size_t D = static_cast<std::size_t>(p_.n_params());
    for (std::size_t i = 0; i < h.size(); ++i) {
      std::string path = json_child("/hessian", i);
      if (!h[i].is_object() || !h[i].contains("row") || !h[i].contains("col") || !h[i].contains("value"))
        throw InputError(f_, path, "needs \"row\", \"col\" and \"value\"");
      only_keys(h[i], f_, path, {"row", "col", "value"});
      auto entry = [&](const char* key) {
        const nlohmann::json& e = h[i].at(key);
        if (!e.is_object() || !e.contains("history") || !e.contains("action"))
          throw InputError(f_, json_child(path, key), "needs \"history\" and \"action\"");
        only_keys(e, f_, json_child(path, key), {"history", "action"});
        return param(e, json_child(path, key));
      };
      int a = entry("row"), b = entry("col");
      const std::string name = "d2H/dtheta " + label(a) + " dtheta " + label(b);
      once(name, path);
      add(name, h[i].at("value"), json_child(path, "value"), r.hessian[static_cast<std::size_t>(a) * D + static_cast<std::size_t>(b)]);
    }
  }

 private:
  const Model& m_;
  const Policy& p_;
  const std::string& f_;
  ValuesCheck& out_;
  std::map<std::string, int> index_;
  std::map<std::string, std::string> seen_;  // each quantity once: a duplicate would be checked twice and count twice
  Rational tol_;

  // The parameter an entry names: its memory state (history) and action in the policy.
  int param(const nlohmann::json& e, const std::string& path) const {
    if (!e.is_object() || !e.contains("history") || !e.at("history").is_array() || !e.contains("action"))
      throw InputError(f_, path, "needs \"history\" (an array) and \"action\"");
    only_keys(e, f_, path, {"history", "action", "value"});
    const std::string action = literal_text(e.at("action"));
    auto it = index_.find(key_of(e.at("history"), action));
    if (it == index_.end()) {
      std::string memory;
      for (int q = 0; q < p_.n_memory() && q < 12; ++q) memory += (q ? " " : "") + p_.history_label(q, m_);
      if (p_.n_memory() > 12) memory += " ... (" + std::to_string(p_.n_memory()) + " in all)";
      std::string history = key_of(e.at("history"), "");
      history.pop_back();  // key_of ends "[...] " + action
      throw InputError(f_, path, "no memory state " + history + " with action " + action + " in the policy",
                       "memory states (histories): " + memory + "; actions: " + joined(m_.actions));
    }
    return it->second;
  }
  void once(const std::string& quantity, const std::string& path) {
    auto [it, fresh] = seen_.emplace(quantity, path);
    if (!fresh) throw InputError(f_, path, "gives " + quantity + " again (first at " + it->second + ")", "give each value once");
  }
};
}  // namespace

ValuesCheck check_values(const Model& m, const Policy& p, const nlohmann::json& v, const std::string& f,
                         const CheckValuesOptions& options) {
  if (!v.is_object() || !v.contains("entropy")) throw InputError(f, "/entropy", "missing \"entropy\"", "give the value of H");
  only_keys(v, f, "", {"entropy", "gradient", "hessian"});
  for (const auto& part : options.require) {
    if (part != "gradient" && part != "hessian")
      throw InputError("", "{require}", "unknown part \"" + part + "\"", "require gradient and/or hessian");
    if (!v.contains(part))
      throw InputError(f, "/" + part, "missing, and {require " + part + "} asks for it", "add the \"" + part + "\" array");
  }
  if (!(options.tolerance > 0) || !std::isfinite(options.tolerance))
    throw InputError("", "{tolerance}", "must be a finite number > 0", "give a tolerance such as 1e-12");

  EngineOptions o;
  o.horizon = options.horizon;
  o.arithmetic = p.has_rational_probabilities() ? Arithmetic::Exact : Arithmetic::Interval;
  o.precision_bits = 128;
  o.log2 = options.log2;
  o.threads = options.threads;
  o.hessian = v.contains("hessian");
  ValuesCheck out;
  out.result = evaluate(m, p, o);
  ValuesReader reader(m, p, f, options.tolerance, out);
  reader.add("H", v.at("entropy"), "/entropy", out.result.entropy);
  if (v.contains("gradient")) reader.gradient(v.at("gradient"), out.result);
  if (v.contains("hessian")) reader.hessian(v.at("hessian"), out.result);
  std::stable_sort(out.values.begin(), out.values.end(),
                   [](const CheckedValue& x, const CheckedValue& y) { return x.error > y.error; });
  for (const auto& c : out.values) out.pass = out.pass && !c.outside;
  return out;
}

}  // namespace apx

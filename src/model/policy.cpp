#include "apx/model/policy.hpp"

#include <iostream>
#include <map>
#include <nlohmann/json.hpp>

#include "apx/common/error.hpp"
#include "apx/common/json_input.hpp"

namespace apx {

Policy empty_policy(const Model& m, int memory) {
  Policy p;
  p.memory = memory;
  p.n_obs = m.n_obs();
  p.n_actions = m.n_actions();
  long long count = 0, layer = 1;
  int fits = -1;
  for (int l = 0; l <= memory; ++l) {
    count += layer;
    if (count > kMaxMemoryStates) break;
    fits = l;
    layer *= m.n_obs();
  }
  if (count > kMaxMemoryStates)
    throw WorkRefused("memory K=" + std::to_string(memory) + " over " + std::to_string(m.n_obs()) +
                      " observations has more than " + std::to_string(kMaxMemoryStates) +
                      " memory states; memory K=" + std::to_string(fits) + " fits");
  std::map<std::vector<int>, int> index;
  p.histories.push_back({});
  index[{}] = 0;
  for (std::size_t i = 0; i < p.histories.size(); ++i) {
    if (static_cast<int>(p.histories[i].size()) == memory) continue;
    for (int o = 0; o < m.n_obs(); ++o) {
      auto h = p.histories[i];
      h.push_back(o);
      index[h] = static_cast<int>(p.histories.size());
      p.histories.push_back(h);
    }
  }
  p.next.assign(p.histories.size(), std::vector<int>(m.n_obs()));
  for (std::size_t q = 0; q < p.histories.size(); ++q)
    for (int o = 0; o < m.n_obs(); ++o) {
      auto h = p.histories[q];
      h.push_back(o);
      if (static_cast<int>(h.size()) > memory) h.erase(h.begin());
      p.next[q][o] = index.at(h);
    }
  return p;
}

Policy zero_logits_policy(const Model& m, int memory) {
  Policy p = empty_policy(m, memory);
  p.param = Parameterization::Logits;
  p.values.assign(p.n_memory(), std::vector<Rational>(m.n_actions(), Rational(0)));
  return p;
}

bool Policy::has_rational_probabilities() const {
  if (param == Parameterization::Probabilities) return true;
  for (const auto& row : values)
    for (const auto& v : row)
      if (v != row[0]) return false;
  return true;
}

std::vector<std::vector<Rational>> Policy::rational_probabilities() const {
  if (param == Parameterization::Probabilities) return values;
  if (!has_rational_probabilities()) throw std::logic_error("softmax of unequal logits is irrational");
  return std::vector<std::vector<Rational>>(values.size(), std::vector<Rational>(n_actions, Rational(1, n_actions)));
}

std::string Policy::history_label(int q, const Model& m) const {
  std::string s = "[";
  for (std::size_t i = 0; i < histories[q].size(); ++i) s += (i ? "," : "") + m.observations[histories[q][i]];
  return s + "]";
}

namespace {
// A row's history as observation indices, at most K of them.
std::vector<int> policy_history_at(const nlohmann::json& row, const std::string& pr, const std::string& file, const Model& m, int K) {
  std::vector<int> h;
  const auto& hj = row.at("history");
  for (std::size_t i = 0; i < hj.size(); ++i) {
    std::string ph = json_child(json_child(pr, "history"), i);
    std::string name = name_at(hj[i], file, ph);
    int o = m.index_of_observation(name);
    if (o < 0) throw InputError(file, ph, "unknown observation \"" + excerpt(name) + "\"", "use the model's observation names");
    h.push_back(o);
  }
  if (static_cast<int>(h.size()) > K)
    throw InputError(file, json_child(pr, "history"), "history of length " + std::to_string(h.size()) + " is longer than memory K=" + std::to_string(K),
                     "shorten the history or raise \"memory\"");
  return h;
}

// A row's values by action; a probability row sums to 1 exactly, or is rescaled under {normalize}.
std::vector<Rational> policy_row_values(const nlohmann::json& row, const std::string& pr, const std::string& file, const Model& m,
                                 const Policy& p, bool normalize) {
  std::string pv = json_child(pr, "values");
  if (!row.contains("values") || !row.at("values").is_object())
    throw InputError(file, pv, "must be an object mapping action names to values");
  const auto& vals = row.at("values");
  std::vector<Rational> v(p.n_actions, Rational(0));
  for (auto it = vals.begin(); it != vals.end(); ++it) {
    std::string pa = json_child(pv, it.key());
    int a = m.index_of_action(it.key());
    if (a < 0) throw InputError(file, pa, "unknown action \"" + excerpt(it.key()) + "\"", "use the model's action names");
    v[a] = rational_at(it.value(), file, pa);
    if (p.param == Parameterization::Probabilities && v[a] < 0) throw InputError(file, pa, "negative probability " + to_display(v[a]));
  }
  if (p.param == Parameterization::Probabilities) require_distribution(v, file, pv, normalize, "probabilities sum");
  return v;
}
}  // namespace

Policy policy_from_json(const nlohmann::json& j, const std::string& file, const Model& m, bool normalize) {
  if (!j.is_object()) throw InputError(file, "", "a policy must be a JSON object");
  if (!j.contains("format") || j.at("format") != "apx-policy/1")
    throw InputError(file, "/format", "expected \"format\": \"apx-policy/1\"", "is this a policy file?");
  if (!j.contains("memory")) throw InputError(file, "/memory", "missing \"memory\" (K)");
  auto kq = rational_at(j.at("memory"), file, "/memory");
  if (kq < 0 || denominator(kq) != 1 || kq > 64)
    throw InputError(file, "/memory", "memory K must be an integer between 0 and 64, found " + to_display(kq));
  int K = static_cast<int>(numerator(kq));
  Policy p;
  try {
    p = empty_policy(m, K);
  } catch (const WorkRefused& e) {
    throw WorkRefused(escape_braces(file) + ": at /memory: " + e.raw());
  }
  p.file = file;
  std::string par = j.contains("parameterization") ? literal_text(j.at("parameterization")) : "probabilities";
  if (par == "probabilities")
    p.param = Parameterization::Probabilities;
  else if (par == "logits")
    p.param = Parameterization::Logits;
  else
    throw InputError(file, "/parameterization", "unknown parameterization \"" + excerpt(par) + "\"", "use \"probabilities\" or \"logits\"");
  // Defaults: a missing row is uniform (all logits 0).
  for (int q = 0; q < p.n_memory(); ++q)
    p.values.push_back(p.param == Parameterization::Logits ? std::vector<Rational>(p.n_actions, Rational(0))
                                                           : std::vector<Rational>(p.n_actions, Rational(1, p.n_actions)));
  std::map<std::vector<int>, int> index;
  for (int q = 0; q < p.n_memory(); ++q) index[p.histories[q]] = q;
  if (!j.contains("rows")) return p;
  const auto& rows = j.at("rows");
  if (!rows.is_array()) throw InputError(file, "/rows", "must be an array of {\"history\": [...], \"values\": {...}}");
  std::vector<bool> seen(p.n_memory(), false);
  for (std::size_t r = 0; r < rows.size(); ++r) {
    std::string pr = json_child("/rows", r);
    const auto& row = rows[r];
    if (!row.is_object() || !row.contains("history") || !row.at("history").is_array())
      throw InputError(file, pr, "a row needs \"history\" (an array of observation names) and \"values\"");
    std::vector<int> h = policy_history_at(row, pr, file, m, K);
    int q = index.at(h);
    if (seen[q]) throw InputError(file, json_child(pr, "history"), "a second row for the same history");
    seen[q] = true;
    const std::vector<Rational> v = policy_row_values(row, pr, file, m, p, normalize);
    p.values[q] = v;
  }
  return p;
}

nlohmann::json policy_to_json(const Policy& p, const Model& m) {
  nlohmann::json j;
  j["format"] = "apx-policy/1";
  j["memory"] = p.memory;
  j["parameterization"] = p.param == Parameterization::Logits ? "logits" : "probabilities";
  j["rows"] = nlohmann::json::array();
  for (int q = 0; q < p.n_memory(); ++q) {
    nlohmann::json h = nlohmann::json::array(), v = nlohmann::json::object();
    for (int o : p.histories[q]) h.push_back(m.observations[o]);
    for (int a = 0; a < p.n_actions; ++a) v[m.actions[a]] = p.values[q][a].str();
    j["rows"].push_back({{"history", h}, {"values", v}});
  }
  return j;
}

Policy load_policy(const std::string& file, const Model& m, bool normalize) {
  return policy_from_json(read_json_file(file), file, m, normalize);
}

}  // namespace apx

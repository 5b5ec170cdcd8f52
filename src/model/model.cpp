#include "apx/model/model.hpp"

#include <iostream>
#include <map>
#include <nlohmann/json.hpp>

#include "apx/common/error.hpp"
#include "apx/common/json_input.hpp"
#include "apx/runtime/run_control.hpp"

namespace apx {

int Model::index_of_observation(const std::string& n) const {
  for (int i = 0; i < n_obs(); ++i)
    if (observations[i] == n) return i;
  return -1;
}
void Model::merge_equal_transitions() {
  if (!action_dependent()) return;
  for (const auto& t : transition_by_action)
    if (t != transition_by_action[0]) return;
  transition = transition_by_action[0];
  transition_by_action.clear();
}
int Model::index_of_action(const std::string& n) const {
  for (int i = 0; i < n_actions(); ++i)
    if (actions[i] == n) return i;
  return -1;
}

namespace {

std::vector<std::string> name_list(const nlohmann::json& j, const char* key, const std::string& file) {
  std::string path = json_child("", key);
  if (!j.contains(key)) throw InputError(file, path, std::string("missing \"") + key + "\"", "add a non-empty array of names");
  const auto& a = j.at(key);
  if (!a.is_array() || a.empty())
    throw InputError(file, path, "must be a non-empty array of distinct names");
  std::vector<std::string> out;
  for (std::size_t i = 0; i < a.size(); ++i) {
    std::string n = name_at(a[i], file, json_child(path, i));
    for (const auto& m : out)
      if (m == n) throw InputError(file, json_child(path, i), "duplicate name \"" + excerpt(n) + "\"", "names must be distinct");
    out.push_back(n);
  }
  return out;
}

int find(const std::vector<std::string>& names, const std::string& n) {
  for (std::size_t i = 0; i < names.size(); ++i)
    if (names[i] == n) return static_cast<int>(i);
  return -1;
}

// Reads {name: prob} over `names` into a dense row, checking that it is a distribution.
std::vector<Rational> read_row(const nlohmann::json& row, const std::vector<std::string>& names, const char* what,
                               const std::string& file, const std::string& path, const LoadOptions& opts) {
  if (!row.is_object()) throw InputError(file, path, "must be an object mapping " + std::string(what) + " names to probabilities");
  std::vector<Rational> out(names.size());
  for (auto it = row.begin(); it != row.end(); ++it) {
    std::string p = json_child(path, it.key());
    int k = find(names, it.key());
    if (k < 0) throw InputError(file, p, "unknown " + std::string(what) + " \"" + excerpt(it.key()) + "\"", "use one of the names declared in the model");
    Rational v = rational_at(it.value(), file, p);
    if (v < 0) throw InputError(file, p, "negative probability " + to_display(v));
    out[k] = v;
  }
  require_distribution(out, file, path, opts.normalize, "row sums");
  return out;
}

// {state: row} for every state (path names the matrix).
std::vector<std::vector<Rational>> read_matrix(const nlohmann::json& tr, const std::vector<std::string>& states,
                                               const std::string& file, const std::string& path, const LoadOptions& opts) {
  if (!tr.is_object()) throw InputError(file, path, "must be an object with one row per state");
  for (auto it = tr.begin(); it != tr.end(); ++it)
    if (find(states, it.key()) < 0) throw InputError(file, json_child(path, it.key()), "unknown state \"" + excerpt(it.key()) + "\"");
  std::vector<std::vector<Rational>> rows;
  for (const auto& s : states) {
    const std::string p = json_child(path, s);
    if (!tr.contains(s)) throw InputError(file, p, "state \"" + s + "\" has no transition row", "every state needs a row summing to 1");
    rows.push_back(read_row(tr.at(s), states, "state", file, p, opts));
  }
  return rows;
}

}  // namespace

Model model_from_json(const nlohmann::json& j, const std::string& file, const LoadOptions& opts) {
  if (!j.is_object()) throw InputError(file, "", "a model must be a JSON object");
  if (!j.contains("format") || j.at("format") != "apx-model/1")
    throw InputError(file, "/format", "expected \"format\": \"apx-model/1\"", "is this a model file?");
  Model m;
  m.file = file;
  if (j.contains("name") && j.at("name").is_string()) m.name = j.at("name").get<std::string>();
  // apx import's timing, read back so that outputs can name the file's horizon; metadata is
  // free-form, so anything else there means apx's own timing (a file's numbers arrive as their
  // literal text, json_input.hpp)
  if (j.contains("metadata") && j.at("metadata").is_object()) {
    const auto& meta = j.at("metadata");
    const auto text = [&](const char* key) {
      const auto it = meta.find(key);
      return it == meta.end() ? std::string() : it->is_string() ? literal_text(*it) : it->dump();
    };
    if (text("apx_steps_per_file_step") == "2") {
      const std::string timing = text("file_horizon_T_is_apx_horizon");
      m.file_first_observe_step = timing == "2T-1" ? 1 : timing == "2T" ? 0 : -1;
    }
  }
  m.states = name_list(j, "states", file);
  m.observations = name_list(j, "observations", file);
  m.actions = name_list(j, "actions", file);
  for (const char* key : {"initial", "emission"})
    if (!j.contains(key)) throw InputError(file, json_child("", key), std::string("missing \"") + key + "\"");
  if (j.contains("transition") == j.contains("transition_by_action"))
    throw InputError(file, j.contains("transition") ? "/transition_by_action" : "/transition",
                     j.contains("transition") ? "both \"transition\" and \"transition_by_action\" are given"
                                              : "missing \"transition\" (or \"transition_by_action\")",
                     "give one: \"transition\" (P(s' | s)) or \"transition_by_action\" (P(s' | s, a) per action)");
  m.initial = read_row(j.at("initial"), m.states, "state", file, "/initial", opts);
  for (int s = 0; s < m.n_states(); ++s)
    if (m.initial[s] > 0) m.initial_support.push_back(s);

  if (j.contains("transition")) {
    m.transition = read_matrix(j.at("transition"), m.states, file, "/transition", opts);
  } else {
    const auto& ta = j.at("transition_by_action");
    if (!ta.is_object()) throw InputError(file, "/transition_by_action", "must be an object with one matrix per action");
    for (auto it = ta.begin(); it != ta.end(); ++it)
      if (find(m.actions, it.key()) < 0)
        throw InputError(file, json_child("/transition_by_action", it.key()), "unknown action \"" + excerpt(it.key()) + "\"",
                         "use one of the actions declared in the model");
    for (const auto& a : m.actions) {
      const std::string p = json_child("/transition_by_action", a);
      if (!ta.contains(a)) throw InputError(file, p, "action \"" + a + "\" has no transition matrix", "every action needs a row for every state");
      m.transition_by_action.push_back(read_matrix(ta.at(a), m.states, file, p, opts));
    }
    m.merge_equal_transitions();
  }

  const auto& em = j.at("emission");
  if (!em.is_object()) throw InputError(file, "/emission", "must be an object with one entry per state");
  for (auto it = em.begin(); it != em.end(); ++it)
    if (find(m.states, it.key()) < 0)
      throw InputError(file, json_child("/emission", it.key()), "unknown state \"" + excerpt(it.key()) + "\"");
  for (const auto& s : m.states) {
    std::string ps = json_child("/emission", s);
    if (!em.contains(s)) throw InputError(file, ps, "state \"" + s + "\" has no emission rows", "give a row for every action");
    const auto& es = em.at(s);
    if (!es.is_object()) throw InputError(file, ps, "must be an object with one row per action");
    for (auto it = es.begin(); it != es.end(); ++it)
      if (find(m.actions, it.key()) < 0)
        throw InputError(file, json_child(ps, it.key()), "unknown action \"" + excerpt(it.key()) + "\"");
    std::vector<std::vector<Rational>> rows;
    for (const auto& a : m.actions) {
      std::string pa = json_child(ps, a);
      if (!es.contains(a)) throw InputError(file, pa, "no emission row for action \"" + a + "\"", "every (state, action) pair needs a row summing to 1");
      rows.push_back(read_row(es.at(a), m.observations, "observation", file, pa, opts));
    }
    m.emission.push_back(std::move(rows));
  }
  return m;
}

nlohmann::json model_to_json(const Model& m) {
  nlohmann::json j;
  j["format"] = "apx-model/1";
  j["name"] = m.name;
  j["states"] = m.states;
  j["observations"] = m.observations;
  j["actions"] = m.actions;
  j["initial"] = nlohmann::json::object();
  for (int s = 0; s < m.n_states(); ++s)
    if (m.initial[s] != 0) j["initial"][m.states[s]] = m.initial[s].str();
  auto matrix = [&](const std::vector<std::vector<Rational>>& t) {
    nlohmann::json out = nlohmann::json::object();
    for (int s = 0; s < m.n_states(); ++s) {
      out[m.states[s]] = nlohmann::json::object();
      for (int u = 0; u < m.n_states(); ++u)
        if (t[s][u] != 0) out[m.states[s]][m.states[u]] = t[s][u].str();
    }
    return out;
  };
  if (m.action_dependent()) {
    for (int a = 0; a < m.n_actions(); ++a) j["transition_by_action"][m.actions[a]] = matrix(m.transition_by_action[a]);
  } else {
    j["transition"] = matrix(m.transition);
  }
  for (int s = 0; s < m.n_states(); ++s) {
    for (int a = 0; a < m.n_actions(); ++a) {
      auto& row = j["emission"][m.states[s]][m.actions[a]];
      row = nlohmann::json::object();
      for (int o = 0; o < m.n_obs(); ++o)
        if (m.emission[s][a][o] != 0) row[m.observations[o]] = m.emission[s][a][o].str();
    }
  }
  return j;
}

Model load_model(const std::string& file, const LoadOptions& opts) {
  return model_from_json(read_json_file(file), file, opts);
}

namespace {
// apx's horizon H in an imported model's file steps: apx steps 0..H hold the observe steps
// f, f + 2, ... (f = Model::file_first_observe_step). The file's horizon T counts its observations
// after s_0's (Cassandra: z_1..z_T; DRN: z_0..z_T), and H is whole when its last step observes;
// otherwise the last step is the act step of the file's a_T, seen with the dummy observation.
struct FileHorizon {
  int steps = 0;  // T
  bool whole = true;
  int whole_below = -1, whole_above = -1;  // apx's horizons of file horizons T and T + 1 (not whole; -1: none)
};
FileHorizon file_horizon(const Model& m, int horizon) {
  const int f = m.file_first_observe_step;
  FileHorizon h;
  const int observed = horizon < f ? 0 : (horizon - f) / 2 + 1;
  h.steps = f == 1 ? observed : observed - 1;
  h.whole = horizon >= f && (horizon - f) % 2 == 0;
  if (!h.whole) {
    h.whole_below = horizon - 1 >= f ? horizon - 1 : -1;
    h.whole_above = horizon + 1;
  }
  return h;
}
}  // namespace

std::string file_horizon_text(const Model& m, int horizon) {
  if (m.file_first_observe_step < 0) return "";
  const bool cassandra = m.file_first_observe_step == 1;
  if (horizon == kInfiniteHorizon) return "file horizon inf (two apx steps per file step)";
  const FileHorizon h = file_horizon(m, horizon);
  const std::string T = std::to_string(h.steps), next = std::to_string(h.steps + 1);
  const std::string actions = h.steps == 1 ? "action a_0" : "actions a_0..a_" + std::to_string(h.steps - 1);
  std::string text = "file horizon " + T + " (" +
                     (h.steps == 0   ? std::string(cassandra ? "no file observation" : "the observation of s_0")
                      : !cassandra   ? "observations of s_0..s_" + T + ", " + actions
                      : h.steps == 1 ? "observation z_1 after " + actions
                                     : "observations z_1..z_" + T + " after " + actions) +
                     "; two apx steps per file step)";
  if (h.whole) return text;
  return text + " and the action a_" + T + " of file step " + next + ": apx's T=" + std::to_string(horizon) +
         " is not a whole number of file steps. Its last step is that act step, whose observation is the dummy one and "
         "whose action the policy picks from the observations before it, so it adds nothing: H is " +
         (h.whole_below >= 0 ? "file horizon " + T + "'s (--horizon " + std::to_string(h.whole_below) + ")"
                             : std::string("H(S0), as before any observation")) +
         "; file horizon " + next + " is --horizon " + std::to_string(h.whole_above);
}

nlohmann::json file_horizon_json(const Model& m, int horizon) {
  if (m.file_first_observe_step < 0) return nullptr;
  const bool infinite = horizon == kInfiniteHorizon;
  const FileHorizon h = infinite ? FileHorizon() : file_horizon(m, horizon);
  return {{"horizon", infinite ? nlohmann::json("inf") : nlohmann::json(h.steps)},
          {"whole_file_steps", h.whole},
          {"text", file_horizon_text(m, horizon)}};
}

}  // namespace apx

// Reading a published training run (trajectory.hpp).
#include "apx/sampling/trajectory.hpp"

#include <sstream>

#include "apx/common/error.hpp"
#include "apx/common/json_input.hpp"

namespace apx {

namespace {
constexpr long kMaxIteration = 1000000000;

// An integer in [0, kMaxIteration], or nullopt (a fraction, a negative or huge value).
std::optional<int> iteration_of(const std::string& text) {
  auto q = parse_rational(text);
  if (!q || *q < 0 || *q > kMaxIteration || denominator(*q) != 1) return std::nullopt;
  return static_cast<int>(numerator(*q).convert_to<long>());
}
}  // namespace

std::vector<TrajectoryEntry> trajectory_from_json(const nlohmann::json& j, const std::string& file, const Model& m) {
  if (!j.is_object() || !j.contains("iterations") || !j["iterations"].is_array())
    throw InputError(file, "/iterations", "missing or not an array", "give {\"iterations\": [{\"iteration\", \"rows\"}]}");
  std::vector<TrajectoryEntry> out;
  const auto& list = j["iterations"];
  for (std::size_t k = 0; k < list.size(); ++k) {
    const auto& entry = list[k];
    const std::string path = json_child("/iterations", k);
    if (!entry.is_object() || !entry.contains("iteration") || !entry.contains("rows"))
      throw InputError(file, path, "needs \"iteration\" and \"rows\"", "give both");
    const nlohmann::json& v = entry["iteration"];
    auto it = is_json_number(v) ? iteration_of(literal_text(v)) : std::nullopt;
    if (!it)
      throw InputError(file, json_child(path, "iteration"), "is not an integer in [0, 1e9]", "write it as a JSON integer");
    nlohmann::json pj = {{"format", "apx-policy/1"},
                         {"memory", j.contains("memory") ? j["memory"] : nlohmann::json(0)},
                         {"parameterization", j.contains("parameterization") ? j["parameterization"] : nlohmann::json("logits")},
                         {"rows", entry["rows"]}};
    out.push_back({*it, policy_from_json(pj, file + " (" + path + ")", m)});
  }
  return out;
}

std::map<int, double> curve_from_text(const std::string& text, const std::string& file) {
  std::istringstream in(text);
  std::string line;
  std::getline(in, line);  // the header
  std::map<int, double> out;
  for (int n = 2; std::getline(in, line); ++n) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty()) continue;
    auto comma = line.find(',');
    auto it = comma == std::string::npos ? std::nullopt : iteration_of(line.substr(0, comma));
    auto v = comma == std::string::npos ? std::nullopt : parse_rational(line.substr(comma + 1));
    if (!it || !v)
      throw InputError(file, "line " + std::to_string(n), "expected iteration,estimate",
                       "give an integer in [0, 1e9] and a number");
    out[*it] = v->convert_to<double>();
  }
  return out;
}

}  // namespace apx

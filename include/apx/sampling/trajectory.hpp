// A published training run, read for `apx crosscheck --trajectory`: its policies per iteration
// (JSON) and its logged estimates (CSV).
#pragma once
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "apx/model/policy.hpp"

namespace apx {

struct TrajectoryEntry {
  int iteration = 0;
  Policy policy;
};

// {"memory": K, "parameterization": "logits", "iterations": [{"iteration": i, "rows": [...]}]}:
// every entry's policy for `m` (the rows as in apx-policy/1). An InputError names `file` and the
// JSON path of the first bad entry; iterations are integers in [0, 1e9].
std::vector<TrajectoryEntry> trajectory_from_json(const nlohmann::json& j, const std::string& file, const Model& m);

// The run's CSV log "iteration,estimate" after a header line: iteration -> estimate (a double:
// the log's numbers are the run's own floating-point estimates). Empty lines are skipped; a bad
// line is an InputError naming `file` and its line.
std::map<int, double> curve_from_text(const std::string& text, const std::string& file);

}  // namespace apx

// Finite-memory observation-based policies (Definition 3 of the paper): the memory state is
// the last (up to) K observations, and each memory state has a softmax row over actions.
#pragma once
#include <nlohmann/json_fwd.hpp>
#include <string>
#include <vector>

#include "apx/model/model.hpp"

namespace apx {

enum class Parameterization { Probabilities, Logits };

struct Policy {
  std::string file;  // where it was read from, for messages
  int memory = 0;  // K
  Parameterization param = Parameterization::Probabilities;
  int n_obs = 0, n_actions = 0;
  std::vector<std::vector<int>> histories;     // memory state index -> observations, oldest first
  std::vector<std::vector<int>> next;          // [q][o] -> memory state after observing o
  std::vector<std::vector<Rational>> values;   // [q][a]: pi(a|q), or the logit theta_{q,a}

  int n_memory() const { return static_cast<int>(histories.size()); }
  int n_params() const { return n_memory() * n_actions; }  // one logit per (q, a)
  int param_index(int q, int a) const { return q * n_actions + a; }
  // Rational probabilities exist for a probabilities policy, and for a logits policy whose
  // rows each have equal logits (uniform rows).
  bool has_rational_probabilities() const;
  std::vector<std::vector<Rational>> rational_probabilities() const;
  std::string history_label(int q, const Model& m) const;  // "[]", "[0]", "[0,1]"
};

// Memory states for K over n_obs observations: every history of length 0..K, shortest first.
// Throws WorkRefused beyond kMaxMemoryStates.
Policy empty_policy(const Model& m, int memory);
// The memory-K policy with every logit 0 (uniform rows): the structure a trainer fills in.
Policy zero_logits_policy(const Model& m, int memory);

Policy load_policy(const std::string& file, const Model& m, bool normalize = false);
// The policy as an `apx-policy/1` object, one row per memory state.
nlohmann::json policy_to_json(const Policy& p, const Model& m);
Policy policy_from_json(const nlohmann::json& j, const std::string& file, const Model& m, bool normalize = false);

// Largest number of memory states apx accepts (sum_{l<=K} |O|^l).
constexpr long long kMaxMemoryStates = 100000;

}  // namespace apx

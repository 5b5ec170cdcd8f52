// The HMM with controllable emissions (Definition 1 of the paper), read exactly; and the general
// POMDP, whose transitions depend on the action too (`transition_by_action` in the file).
#pragma once
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json_fwd.hpp>

#include "apx/numbers/rational.hpp"

namespace apx {

struct Model {
  std::string name;
  std::string file;
  std::vector<std::string> states, observations, actions;
  std::vector<Rational> initial;                         // mu_0[s]
  // The paper's class: one matrix, [s][s'] = P(s' | s). Empty in a general model.
  std::vector<std::vector<Rational>> transition;
  // A general POMDP: [a][s][s'] = P(s' | s, a). Empty in the paper's class (a file whose actions
  // all have the same rows is read into `transition` and takes the one-matrix paths).
  std::vector<std::vector<std::vector<Rational>>> transition_by_action;
  std::vector<std::vector<std::vector<Rational>>> emission;  // [s][a][o] = E(o | s, a)
  std::vector<int> initial_support;                      // S_0: states with mu_0 > 0
  // A model apx import wrote (its metadata: apx_steps_per_file_step 2, file_horizon_T_is_apx_horizon
  // "2T-1" or "2T"): each file step is two apx steps, an act step (the file's action, a dummy
  // observation) and an observe step (the file's observation), and apx step 0 or 1 is the first
  // observe step (1: Cassandra, act first; 0: DRN, s_0 observed first). -1: apx's own timing.
  int file_first_observe_step = -1;

  int n_states() const { return static_cast<int>(states.size()); }
  int n_obs() const { return static_cast<int>(observations.size()); }
  int n_actions() const { return static_cast<int>(actions.size()); }
  bool action_dependent() const { return !transition_by_action.empty(); }
  // The transition matrices (1 in the paper's class, |A| in a general model) and the one that
  // action a uses: what a per-matrix table is sized and indexed by.
  int n_transition_matrices() const { return action_dependent() ? n_actions() : 1; }
  int transition_index(int a) const { return action_dependent() ? a : 0; }
  // P(. | ., a): the one matrix in the paper's class
  const std::vector<std::vector<Rational>>& transition_of(int a) const {
    return action_dependent() ? transition_by_action[static_cast<std::size_t>(a)] : transition;
  }
  // Where every action's matrix is the same, the one `transition` instead (the paper's class,
  // as formats.md says such a file means).
  void merge_equal_transitions();
  int index_of_observation(const std::string& name) const;  // -1 when unknown
  int index_of_action(const std::string& name) const;
};

// The transition matrices' nonzero entries as rows, the one table every computation builds
// from: [transition_index(a)][x] = (y, convert(P(y | x, a))) for y in order.
template <class T>
using SparseTransitions = std::vector<std::vector<std::vector<std::pair<int, T>>>>;
template <class Convert>
auto sparse_transitions(const Model& m, Convert convert) {
  using T = decltype(convert(std::declval<const Rational&>()));
  const int N = m.n_states();
  SparseTransitions<T> rows(m.n_transition_matrices(), std::vector<std::vector<std::pair<int, T>>>(N));
  for (int a = 0; a < m.n_transition_matrices(); ++a)
    for (int x = 0; x < N; ++x)
      for (int y = 0; y < N; ++y) {
        const Rational& p = m.transition_of(a)[x][y];
        if (p != 0) rows[a][x].emplace_back(y, convert(p));
      }
  return rows;
}

struct LoadOptions {
  bool normalize = false;  // renormalise rows that do not sum to 1, with a warning
};

// Reads an `apx-model/1` file. Throws InputError naming the file and JSON path.
// An imported model's horizon in its file's steps (Model::file_first_observe_step), beside
// apx's: the file horizon, and for an apx horizon that ends on an act step what that adds (the
// next file step's action alone, so H is the file horizon's). "" / null in apx's own timing.
std::string file_horizon_text(const Model& m, int horizon);
nlohmann::json file_horizon_json(const Model& m, int horizon);
Model load_model(const std::string& file, const LoadOptions& opts = {});
Model model_from_json(const nlohmann::json& j, const std::string& file, const LoadOptions& opts = {});
// The model as an `apx-model/1` object (exact fractions as strings; zero entries left out).
nlohmann::json model_to_json(const Model& m);

}  // namespace apx

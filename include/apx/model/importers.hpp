// Models from other tools' files: Cassandra's .pomdp (pomdp-solve) and Storm's explicit DRN
// format for POMDPs, mapped exactly onto apx-model/1 (docs/import.md has the proof).
//
// The timing of both files differs from apx's. There the agent acts at s_t, the state moves to
// s_{t+1} ~ T(.|s_t, a_t), and the observation of the new state follows the move (Cassandra:
// z_{t+1} ~ O(.|a_t, s_{t+1}); DRN: the state's own observation, of s_0 too); the next action
// sees it. In apx, o_t is emitted by s_t under a_t and then the state moves, so an observation
// cannot depend on the move that follows it in the same step. The mapping gives each step of the
// file two apx steps:
//   act step (state s):       emits the dummy observation "none"; action a moves to the observe
//                             state (s', a) with probability T(s'|s, a);
//   observe step (state (s', a)): emits z with probability O(z|a, s') whatever the action, and
//                             returns to the act state s'. Observe states of s' whose rows O(.|a, s')
//                             agree are one state (named "s'@*" when every action's agrees).
// A file's run a_0, z_1, ..., a_{T-1}, z_T is apx's run at horizon 2T-1 (Cassandra: the act step
// first) or 2T (DRN: the observe step of s_0 first); the actions apx's policy takes at observe
// steps change nothing, and an apx policy that sees the last 2K observations sees the file's last
// K. The initial states are the file's, one to one, so H(S0|Y) is the file's H(s_0 | z, a).
#pragma once
#include <optional>
#include <string>
#include <vector>

#include "apx/model/model.hpp"

namespace apx {

// How the importer treats the file's decimals (read exactly by default).
struct ImportOptions {
  // Replace each number by the simplest rational within this distance (0.15000000000000002 ->
  // 3/20 for 1e-9): the fraction with the smallest denominator in [x - tol, x + tol]. A row the
  // file gives within tol of summing to 1 then sums to exactly 1: the remainder goes to the entry
  // it moves least (observe_act.hpp's check_rows), and the report says so.
  std::optional<Rational> rationalize;
  // Divide each row (start, T(.|s, a), O(.|a, s')) by its exact sum.
  bool normalize = false;
  // DRN: an action that some states offer and this state does not. "stay": apx gives it a
  // self-loop there (and says so); "refuse": an error naming the state.
  std::string missing_actions = "stay";
};

struct ImportReport {
  std::vector<std::string> notes;  // what was read and ignored, or decided, one line each
  Rational largest_change = 0;     // over every number, by --rationalize and --normalize together
  std::string largest_change_at;   // "line L" of the number changed most ("" when none changed)
  int file_states = 0, file_actions = 0, file_observations = 0;
  int steps_per_file_step = 2;
  int first_observe_step = 1;      // 1 for Cassandra (act first), 0 for DRN (observe s_0 first)
};

// The simplest rational in [x - tol, x + tol] (smallest denominator, then smallest numerator);
// exact, tol >= 0.
Rational simplest_rational_within(const Rational& x, const Rational& tol);

// q in decimal with 3 significant digits, rounded from the exact value ("3.33e-7"): how the
// importers' report and messages show changes and distances beside (or instead of) long fractions.
std::string three_digits(const Rational& q);

// Throw InputError naming FILE, the line and column, what was expected and the fix.
Model import_cassandra(const std::string& file, const ImportOptions& options, ImportReport& report);
Model import_cassandra_text(const std::string& text, const std::string& file, const ImportOptions& options,
                            ImportReport& report);
Model import_drn(const std::string& file, const ImportOptions& options, ImportReport& report);
Model import_drn_text(const std::string& text, const std::string& file, const ImportOptions& options,
                      ImportReport& report);

// The dummy observation's name in an imported model: "none", or "none'" ... where a file's own
// observation is called that.
std::string dummy_observation_name(const std::vector<std::string>& file_observations);

}  // namespace apx

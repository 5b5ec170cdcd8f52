// The finite-horizon product of a model and a policy as a Storm DRN Markov chain (apx export drn).
#pragma once
#include <cstdint>
#include <string>

#include "apx/model/model.hpp"
#include "apx/model/policy.hpp"

namespace apx {

struct DrnExportOptions {
  int horizon = 0;
  std::uint64_t max_states = 2000000;  // refused (WorkRefused) beyond this many product states
};

struct DrnExportSummary {
  std::uint64_t states = 0, transitions = 0;
  bool exact = true;  // rational fractions; false: the policy's softmax rows as doubles
};

// The chain of apx's process (formats.md's timing) up to horizon T. Its states are (t, q, s, o):
// step t = 0..T+1, the memory q after o_{0:t-1}, the state s_t, and the last observation
// o_{t-1} (none at t = 0), reachable from a root state `init` that moves to (0, [], s0, none)
// with mu_0(s0). From (t, q, s, o') with t <= T the chain moves to (t+1, next(q, o), s', o) with
// probability sum_a pi(a|q) E(o|s, a) P(s'|s, a); the layer t = T+1 is absorbing. Labels: init,
// obs_<k>_<word> (the last observation, index k in the model, word its name with every character
// but letters, digits and '_' replaced by '_'), step_<t>, done (t = T+1). Fractions are exact for
// a rational-probability policy; a logit policy's rows are written as doubles. The text is
// built whole before anything is returned (WorkRefused past max_states; InputError when two
// observations' names give the same word, so that each word names one observation).
std::string export_drn(const Model& m, const Policy& p, const DrnExportOptions& options, DrnExportSummary& summary);

}  // namespace apx

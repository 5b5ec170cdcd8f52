// future_classes (bounds.hpp): the coarsest probabilistic bisimulation of the states with respect
// to the emissions and the transitions, by partition refinement in exact rationals.
//
// Why it is sound (docs/horizon.md, Theorem 3): if x ~ x' implies e(o | x, a) = e(o | x', a) and
// P(C | x, a) = P(C | x', a) for every action a, observation o and class C, then by induction on
// the length of an action-observation word w, P(w | x) = P(w | x'):
//   P((a, o) w | x) = e(o | x, a) sum_C P(C | x, a) P(w | C),
// where P(w | C) is well defined by the induction hypothesis. So states of one class have the same
// law of future observations under every observation-based policy.
#include <algorithm>
#include <map>
#include <utility>
#include <vector>

#include "apx/engine/bounds.hpp"

namespace apx {

std::vector<int> future_classes(const Model& m) {
  const int N = m.n_states(), nA = m.n_actions(), nO = m.n_obs();
  const auto trans = sparse_transitions(m, [](const Rational& p) { return p; });
  // Start from the emission rows: states with different rows differ at once.
  std::vector<int> cls(N, 0);
  {
    std::map<std::vector<Rational>, int> ids;
    for (int x = 0; x < N; ++x) {
      std::vector<Rational> row;
      row.reserve(static_cast<std::size_t>(nA) * nO);
      for (int a = 0; a < nA; ++a)
        for (int o = 0; o < nO; ++o) row.push_back(m.emission[x][a][o]);
      cls[x] = ids.emplace(std::move(row), static_cast<int>(ids.size())).first->second;
    }
  }
  // Refine by (own class, per action the probabilities into each class) until stable: each round
  // splits a class or ends, so at most N rounds.
  std::size_t classes = static_cast<std::size_t>(*std::max_element(cls.begin(), cls.end())) + 1;
  for (;;) {
    std::map<std::pair<int, std::vector<std::pair<int, Rational>>>, int> ids;
    std::vector<int> next(N);
    for (int x = 0; x < N; ++x) {
      std::vector<std::pair<int, Rational>> sig;  // (a * N + class, P(class | x, a)), sorted
      for (int a = 0; a < m.n_transition_matrices(); ++a) {
        std::map<int, Rational> into;
        for (const auto& [y, p] : trans[a][x]) into[cls[y]] += p;
        for (auto& [c, p] : into) sig.emplace_back(a * N + c, std::move(p));
      }
      next[x] = ids.emplace(std::make_pair(cls[x], std::move(sig)), static_cast<int>(ids.size())).first->second;
    }
    cls = std::move(next);
    if (ids.size() == classes) break;  // no class split
    classes = ids.size();
  }
  return cls;
}

}  // namespace apx

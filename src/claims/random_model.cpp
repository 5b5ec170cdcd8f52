#include "apx/claims/random_model.hpp"

#include <random>

namespace apx {

namespace {
// A random distribution over n outcomes with rational entries; some forced to zero.
std::vector<Rational> random_row(std::mt19937_64& rng, int n, double zero_fraction, int denominator) {
  std::uniform_int_distribution<int> weight(1, denominator);
  std::bernoulli_distribution zero(zero_fraction);
  std::vector<long> w(n);
  long total = 0;
  for (int i = 0; i < n; ++i) {
    w[i] = zero(rng) ? 0 : weight(rng);
    total += w[i];
  }
  if (total == 0) {
    std::uniform_int_distribution<int> pick(0, n - 1);
    w[pick(rng)] = 1;
    total = 1;
  }
  std::vector<Rational> row(n);
  for (int i = 0; i < n; ++i) row[i] = Rational(w[i], total);
  return row;
}
}  // namespace

Model random_model(std::uint64_t seed, const RandomModelSpec& spec) {
  std::mt19937_64 rng(seed);
  Model m;
  m.name = "random-" + std::to_string(seed);
  for (int i = 0; i < spec.states; ++i) m.states.push_back("s" + std::to_string(i));
  for (int i = 0; i < spec.observations; ++i) m.observations.push_back("o" + std::to_string(i));
  for (int i = 0; i < spec.actions; ++i) m.actions.push_back("a" + std::to_string(i));
  m.initial = random_row(rng, spec.states, spec.zero_fraction, spec.denominator);
  for (int s = 0; s < spec.states; ++s) m.transition.push_back(random_row(rng, spec.states, spec.zero_fraction, spec.denominator));
  for (int s = 0; s < spec.states; ++s) {
    std::vector<std::vector<Rational>> rows;
    for (int a = 0; a < spec.actions; ++a)
      rows.push_back(random_row(rng, spec.observations, spec.zero_fraction, spec.denominator));
    m.emission.push_back(rows);
  }
  for (int s = 0; s < spec.states; ++s)
    if (m.initial[s] > 0) m.initial_support.push_back(s);
  if (spec.action_dependent && spec.actions > 1) {
    m.transition_by_action.push_back(m.transition);
    for (int a = 1; a < spec.actions; ++a) {
      std::vector<std::vector<Rational>> t;
      for (int s = 0; s < spec.states; ++s) t.push_back(random_row(rng, spec.states, spec.zero_fraction, spec.denominator));
      m.transition_by_action.push_back(t);
    }
    m.transition.clear();
    m.merge_equal_transitions();
  }
  return m;
}

Policy random_policy(std::uint64_t seed, const Model& m, int memory, bool logits, double zero_fraction) {
  std::mt19937_64 rng(seed ^ 0x5bd1e995u);
  Policy p = empty_policy(m, memory);
  p.param = logits ? Parameterization::Logits : Parameterization::Probabilities;
  std::uniform_int_distribution<int> logit(-8, 8);
  for (int q = 0; q < p.n_memory(); ++q) {
    if (logits) {
      std::vector<Rational> row(m.n_actions());
      for (auto& x : row) x = Rational(logit(rng), 4);
      p.values.push_back(row);
    } else {
      p.values.push_back(random_row(rng, m.n_actions(), zero_fraction, 6));
    }
  }
  return p;
}

}  // namespace apx

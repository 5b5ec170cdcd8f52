// Conditional probabilities of the perception process, each from its definition (ratios of
// sums over state paths), for the checks of Proposition 3.
#pragma once
#include "apx/claims/claims.hpp"

namespace apx::proofs {

// P_theta(y_{0:i-1}) with the empty prefix having probability 1.
inline Rational joint_prefix(const CheckCase& c, const Sequence& y, std::size_t length, int s0 = -1) {
  return length == 0 ? Rational(1) : joint_by_paths(c.model, c.policy, prefix(y, length), s0);
}
inline Rational open_prefix(const CheckCase& c, const Sequence& y, std::size_t length, int s0 = -1) {
  return length == 0 ? Rational(1) : open_loop_by_paths(c.model, prefix(y, length), s0);
}

// P(s_i = s, o_{0:i-1} | a_{0:i-1}): the sum over the state paths s_{0:i} that end in s.
inline Rational state_and_past(const Model& m, const Sequence& y, std::size_t i, int s) {
  if (i == 0) return m.initial[s];
  Rational sum = 0;
  const auto& P = m.transition_of(y.actions[i - 1]);  // s_i ~ P(.|s_{i-1}, a_{i-1})
  for (int r = 0; r < m.n_states(); ++r) {
    if (P[r][s] == 0) continue;
    Rational e = m.emission[r][y.actions[i - 1]][y.observations[i - 1]];
    if (e != 0) sum += state_and_past(m, y, i - 1, r) * e * P[r][s];
  }
  return sum;
}

// P(o_i | a_{0:i}, o_{0:i-1}) = sum_s E(o_i | s, a_i) P(s_i = s | a_{0:i-1}, o_{0:i-1}); nullopt
// when the past has probability 0.
inline std::optional<Rational> filtered_observation(const CheckCase& c, const Sequence& y, std::size_t i) {
  Rational past = open_prefix(c, y, i);
  if (past == 0) return std::nullopt;
  Rational sum = 0;
  for (int s = 0; s < c.model.n_states(); ++s)
    sum += c.model.emission[s][y.actions[i]][y.observations[i]] * state_and_past(c.model, y, i, s);
  return Rational(sum / past);
}

inline Rational product(const std::vector<Rational>& v) {
  Rational p = 1;
  for (const auto& x : v) p *= x;
  return p;
}

}  // namespace apx::proofs

// The paper's observable operators A_{o|a} = T diag(O^a[o, .]) as exact rational Eigen matrices
// (on a general POMDP T is the action's own T_a: A_{o|a} = T_a diag(O^a[o, .]))
// (Eigen's NumTraits for Boost.Multiprecision come from boost/multiprecision/eigen.hpp).
#pragma once
#include <Eigen/Dense>
#include <boost/multiprecision/eigen.hpp>

#include "apx/claims/claims.hpp"

namespace apx::proofs {

using RationalMatrix = Eigen::Matrix<Rational, Eigen::Dynamic, Eigen::Dynamic>;
using RationalVector = Eigen::Matrix<Rational, Eigen::Dynamic, 1>;

inline RationalMatrix operator_matrix(const Model& m, int a, int o) {
  const int N = m.n_states();
  RationalMatrix T(N, N), O = RationalMatrix::Zero(N, N);
  for (int i = 0; i < N; ++i)
    for (int j = 0; j < N; ++j) T(i, j) = m.transition_of(a)[j][i];  // T[i,j] = P(X_{t+1} = i | X_t = j)
  for (int j = 0; j < N; ++j) O(j, j) = m.emission[j][a][o];
  RationalMatrix A = T * O;
  return A;
}

inline RationalVector initial_vector(const Model& m) {
  RationalVector mu(m.n_states());
  for (int s = 0; s < m.n_states(); ++s) mu(s) = m.initial[s];
  return mu;
}

// 1_N^T A_{o_t|a_t} ... A_{o_0|a_0} v
inline Rational operator_product(const Model& m, const Sequence& y, RationalVector v) {
  for (std::size_t i = 0; i < y.actions.size(); ++i) {
    RationalVector next = operator_matrix(m, y.actions[i], y.observations[i]) * v;
    v = next;
  }
  Rational sum = v.sum();
  return sum;
}

}  // namespace apx::proofs

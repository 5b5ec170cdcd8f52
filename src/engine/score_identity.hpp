// The score identity's last step, shared by tree and merged modes (RunContext::assemble_score)
// and bounds mode (bounds/policy.cpp): the gradient and Hessian of F = sum_y P_theta(y) phi(y)
// (phi not depending on theta, as the posterior entropy does not) from the count sums
//   A_i  = sum_y P(y) phi(y) N_i(y),   B_ij = sum_y P(y) phi(y) N_i(y) N_j(y),
// N_i(y) the visits of label i = q * |A| + a along y. With s(y) = N(y) - pi N_q(y) =
// grad log P_theta(y) and -N_q pi_a ([a = c] - pi_c) its second derivative (softmax policy):
//   dF/dtheta_i              = A_i - pi_i A_{q(i)},   A_q = sum_a A_{q,a}
//   d2F/dtheta_i dtheta_j    = B_ij - pi_j B_{i,q'} - pi_i B_{q,j} + pi_i pi_j B_{q,q'}
//                              - [q = q'] pi_a ([a = c] - pi_c) A_q
// for i = (q, a), j = (q', c), B_{i,q'} = sum_c B_{i,(q',c)} and so on. Written once over the
// number type R (MPFI, double intervals, doubles: interval types give enclosures of the
// combination of enclosures). Internal to src/engine/.
#pragma once
#include <cstddef>
#include <vector>

namespace apx::engine {

// a (A, D entries) becomes the gradient in place; b (B, D x D row-major, full), when not null,
// becomes the Hessian's upper triangle (i <= j; the rest as it was). pi[i] = pi(a | q).
template <class R>
void score_derivatives(const std::vector<R>& pi, int n_actions, std::vector<R>& a, std::vector<R>* b) {
  const std::size_t D = a.size(), nA = static_cast<std::size_t>(n_actions), nQ = D / nA;
  std::vector<R> aq(nQ, R(0));  // A_q
  for (std::size_t i = 0; i < D; ++i) aq[i / nA] += a[i];
  for (std::size_t i = 0; i < D; ++i) a[i] = a[i] - pi[i] * aq[i / nA];
  if (!b) return;
  const std::vector<R> B = *b;
  std::vector<R> b_iq(D * nQ, R(0)), b_qq(nQ * nQ, R(0));  // B_{i,q'}, B_{q,q'}
  for (std::size_t i = 0; i < D; ++i)
    for (std::size_t j = 0; j < D; ++j) b_iq[i * nQ + j / nA] += B[i * D + j];
  for (std::size_t i = 0; i < D; ++i)
    for (std::size_t q2 = 0; q2 < nQ; ++q2) b_qq[(i / nA) * nQ + q2] += b_iq[i * nQ + q2];
  for (std::size_t i = 0; i < D; ++i)
    for (std::size_t j = i; j < D; ++j) {
      const std::size_t q = i / nA, q2 = j / nA;
      R v = B[i * D + j] - pi[j] * b_iq[i * nQ + q2] - pi[i] * b_iq[j * nQ + q] + pi[i] * pi[j] * b_qq[q * nQ + q2];
      if (q == q2) v -= pi[i] * (R(i == j ? 1 : 0) - pi[j]) * aq[q];
      (*b)[i * D + j] = v;
    }
}

}  // namespace apx::engine

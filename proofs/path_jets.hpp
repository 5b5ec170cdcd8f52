// Derivatives of P_theta(s0, y) taken through the path sum itself, for the left sides of
// Propositions 4 and 5 and of T2.b and T2.e.
//
// P_theta(s0, y) = sum over state paths s_{0:T} of
//   mu(s0) prod_t pi_theta(a_t | q_t [, s_t]) E(o_t | s_t, a_t) T(s_t, s_{t+1}).
// The forward recursion over hidden states carries, per state, a jet of the partial path sum:
// its value and its derivatives in the logits (gradient, and the Hessian when asked), exact
// rationals. Every factor of every path enters by the product rule, the policy's included, and
// the policy's factor is a callback of (step, memory state, hidden state, action). Nothing
// assumes that P_theta(s0, y) factors as mu W_theta(y) F(s0, y): a process whose actions depend
// on the hidden state (outside the paper's class, where that factorisation fails) is
// differentiated the same way, so a check built on these jets can refute a false claim.
//
// The softmax factor comes from the softmax's definition, not from its Jacobian formula: at the
// current logits, pi_b(theta + d) = pi_b e^{d_b} / sum_c pi_c e^{d_c}, with e^{d} = 1 + d + d^2/2
// truncated at order 2 (d is the jet of one logit's displacement). The right sides of the
// claims use the closed forms [a=b] - pi_a and -pi_a([a=c] - pi_c); the two share only the
// policy's probabilities and the memory update.
#pragma once
#include <functional>

#include "gradients.hpp"

namespace apx::proofs {

// A truncated Taylor polynomial of order 1 (h empty) or 2 in n logits.
struct Jet {
  Rational v;
  std::vector<Rational> g;  // n
  std::vector<Rational> h;  // n * n (row-major) at order 2, empty at order 1
  std::size_t n() const { return g.size(); }
  bool second() const { return !h.empty(); }
};

inline Jet jet_constant(const Rational& c, std::size_t n, bool second) {
  return Jet{c, std::vector<Rational>(n, Rational(0)), std::vector<Rational>(second ? n * n : 0, Rational(0))};
}

// e^{d_k} for the displacement d_k of logit k: value 1, gradient e_k, Hessian e_k e_k^T.
inline Jet jet_exp_of_logit(std::size_t k, std::size_t n, bool second) {
  Jet j = jet_constant(Rational(1), n, second);
  j.g[k] = 1;
  if (second) j.h[k * n + k] = 1;
  return j;
}

inline Jet operator+(Jet a, const Jet& b) {
  a.v += b.v;
  for (std::size_t k = 0; k < a.g.size(); ++k) a.g[k] += b.g[k];
  for (std::size_t k = 0; k < a.h.size(); ++k) a.h[k] += b.h[k];
  return a;
}

inline Jet scaled(Jet a, const Rational& c) {
  a.v *= c;
  for (auto& x : a.g) x *= c;
  for (auto& x : a.h) x *= c;
  return a;
}

// (ab)' = a'b + ab'; (ab)'' = a''b + a'b'^T + b'a'^T + ab''.
inline Jet operator*(const Jet& a, const Jet& b) {
  const std::size_t n = a.n();
  Jet r = jet_constant(a.v * b.v, n, a.second());
  for (std::size_t k = 0; k < n; ++k) r.g[k] = a.g[k] * b.v + a.v * b.g[k];
  if (a.second())
    for (std::size_t k = 0; k < n; ++k)
      for (std::size_t l = 0; l < n; ++l)
        r.h[k * n + l] = a.h[k * n + l] * b.v + a.g[k] * b.g[l] + b.g[k] * a.g[l] + a.v * b.h[k * n + l];
  return r;
}

// 1/x: (1/x)' = -x'/x^2; (1/x)'' = 2 x'x'^T / x^3 - x''/x^2. x.v must be nonzero.
inline Jet reciprocal(const Jet& x) {
  const std::size_t n = x.n();
  const Rational inv = 1 / x.v, inv2 = inv * inv;
  Jet r = jet_constant(inv, n, x.second());
  for (std::size_t k = 0; k < n; ++k) r.g[k] = -x.g[k] * inv2;
  if (x.second())
    for (std::size_t k = 0; k < n; ++k)
      for (std::size_t l = 0; l < n; ++l) r.h[k * n + l] = 2 * x.g[k] * x.g[l] * inv2 * inv - x.h[k * n + l] * inv2;
  return r;
}

// The policy's factor of one path at step t: pi(a | q, s) as a jet in the logits `params`.
using PolicyFactor = std::function<Jet(int t, int q, int s, int a)>;

// The softmax row of memory state q at the current logits, displaced by the jets of its logits,
// with optional positive weights per action (1 for the paper's class): w_b pi_b e^{d_b} /
// sum_c w_c pi_c e^{d_c}.
inline Jet softmax_factor(const std::vector<Rational>& pi_row, const std::vector<Rational>& weight, int q, int b,
                          const std::vector<int>& params, bool second) {
  const int nA = static_cast<int>(pi_row.size());
  const std::size_t n = params.size();
  auto slot = [&](int a) {
    for (std::size_t k = 0; k < n; ++k)
      if (params[k] == q * nA + a) return k;
    throw std::logic_error("softmax_factor: logit not among the parameters");
  };
  Jet den = jet_constant(Rational(0), n, second), num = den;
  for (int c = 0; c < nA; ++c) {
    Jet term = scaled(jet_exp_of_logit(slot(c), n, second), weight[c] * pi_row[c]);
    if (c == b) num = term;
    den = den + term;
  }
  return num * reciprocal(den);
}

// The paper's class: pi_theta(a | q), the same for every hidden state.
inline PolicyFactor paper_policy_factor(const Policy& p, const std::vector<int>& params, bool second) {
  auto pi = std::make_shared<std::vector<std::vector<Rational>>>(p.rational_probabilities());
  auto ones = std::make_shared<std::vector<Rational>>(p.n_actions, Rational(1));  // built once, not per factor
  return [pi, ones, params, second](int, int q, int, int a) { return softmax_factor((*pi)[q], *ones, q, a, params, second); };
}

// The jet of P_theta(s0, y) (s0 >= 0) or of P_theta(y) (s0 = -1), by the forward recursion.
inline Jet joint_jet(const Model& m, const Policy& p, const Sequence& y, int s0, std::size_t n, bool second,
                     const PolicyFactor& factor) {
  const int N = m.n_states();
  std::vector<Jet> alpha(N, jet_constant(Rational(0), n, second));
  for (int s = 0; s < N; ++s)
    if (s0 < 0 || s == s0) alpha[s].v = m.initial[s];
  int q = 0;
  for (std::size_t t = 0; t < y.actions.size(); ++t) {
    const int a = y.actions[t], o = y.observations[t];
    for (int s = 0; s < N; ++s)
      if (alpha[s].v != 0) alpha[s] = scaled(alpha[s] * factor(static_cast<int>(t), q, s, a), m.emission[s][a][o]);
    if (t + 1 < y.actions.size()) {
      std::vector<Jet> next(N, jet_constant(Rational(0), n, second));
      for (int s = 0; s < N; ++s) {
        if (alpha[s].v == 0) continue;  // a zero value has zero derivatives: every factor is >= 0
        for (int u = 0; u < N; ++u)
          if (m.transition_of(a)[s][u] != 0) next[u] = next[u] + scaled(alpha[s], m.transition_of(a)[s][u]);
      }
      alpha.swap(next);
    }
    q = p.next[q][o];
  }
  Jet sum = jet_constant(Rational(0), n, second);
  for (const Jet& j : alpha) sum = sum + j;
  return sum;
}

// The comparisons of P4, P5.a, P5.b, T2.b and T2.e, each for a given policy factor (the claims
// register them with paper_policy_factor; the tests also run them on a process outside the
// paper's class, where they must find differences). `make_factor(params, second)` builds the
// factor for one sequence's parameters.
using FactorMaker = std::function<PolicyFactor(const std::vector<int>& params, bool second)>;
using Emit = std::function<bool(Comparison&&)>;
void p4_comparisons(const CheckCase& c, const FactorMaker& make_factor, const Emit& emit);
void p5a_comparisons(const CheckCase& c, const FactorMaker& make_factor, const Emit& emit);
void p5b_comparisons(const CheckCase& c, const FactorMaker& make_factor, const Emit& emit);
void t2b_comparisons(const CheckCase& c, const FactorMaker& make_factor, const Emit& emit);
void t2e_comparisons(const CheckCase& c, const FactorMaker& make_factor, const Emit& emit);
// P5's shared loop (P5.a.cpp): for every y in Y_theta, s0 with P(s0, y) > 0 and logit k of the
// memory states y visits, the comparison lhs(jet of P(s0, y), jet of P(y), k) = 0.
void posterior_comparisons(const CheckCase& c, const FactorMaker& make_factor, const Emit& emit,
                           const std::function<Rational(const Jet&, const Jet&, std::size_t)>& lhs);

inline FactorMaker paper_factor_maker(const Policy& p) {
  return [&p](const std::vector<int>& params, bool second) { return paper_policy_factor(p, params, second); };
}

}  // namespace apx::proofs

// Derivatives in the softmax logits of the quantities in Propositions 4 and 5 and Theorem 2,
// each computed from its definition: P_theta(y | s0) and P_theta(y) as sums over state paths
// of prod_i pi(a_i | q_i) times the model's factors, differentiated by the product rule.
// Only the logits of the memory states that y visits can matter; `params` lists them.
#pragma once
#include <map>

#include "process.hpp"

namespace apx::proofs {

template <class T>
struct SequenceDerivativesT {
  std::vector<int> params;          // parameter indices q * |A| + a, sorted
  T w;                              // W = prod_i pi(a_i | q_i)
  std::vector<T> dw;                // dW / dtheta_params[k]
  std::vector<T> d2w;               // d2W / dtheta_k dtheta_l, row-major
  std::vector<int> memory;          // q_i for i = 0..t
};
using SequenceDerivatives = SequenceDerivativesT<Rational>;

// d pi(b|q) / d theta_{q,a} = pi_b ([a=b] - pi_a);
// d2 pi(b|q) / d theta_{q,a} d theta_{q,c} = pi_b ([a=b]-pi_a)([b=c]-pi_c) - pi_b pi_c ([a=c]-pi_a).
// pi[q][a] are the policy's probabilities: rationals, or certified enclosures of a softmax.
template <class T>
SequenceDerivativesT<T> weight_derivatives(const std::vector<std::vector<T>>& pi, const Policy& p, const Sequence& y) {
  SequenceDerivativesT<T> d;
  const int nA = p.n_actions;
  auto delta = [](int a, int b) { return T(a == b ? 1 : 0); };
  int q = 0;
  for (std::size_t i = 0; i < y.actions.size(); ++i) {
    d.memory.push_back(q);
    q = p.next[q][y.observations[i]];
  }
  std::map<int, int> slot;
  for (int m : d.memory)
    for (int a = 0; a < nA; ++a) slot.emplace(m * nA + a, 0);
  for (auto& [k, v] : slot) {
    v = static_cast<int>(d.params.size());
    d.params.push_back(k);
  }
  const std::size_t n = d.params.size();
  d.w = 1;
  d.dw.assign(n, T(0));
  d.d2w.assign(n * n, T(0));
  for (std::size_t i = 0; i < y.actions.size(); ++i) {
    const int qi = d.memory[i], b = y.actions[i];
    const auto& r = pi[qi];
    std::vector<T> fg(n, T(0)), fh(n * n, T(0));
    for (int a = 0; a < nA; ++a) {
      fg[slot[qi * nA + a]] = r[b] * (delta(a, b) - r[a]);
      for (int c = 0; c < nA; ++c)
        fh[slot[qi * nA + a] * n + slot[qi * nA + c]] =
            r[b] * (delta(a, b) - r[a]) * (delta(b, c) - r[c]) - r[b] * r[c] * (delta(a, c) - r[a]);
    }
    const T fv = r[b];
    // (W f)'' = W'' f + W' f'^T + f' W'^T + W f''; (W f)' = W' f + W f'
    std::vector<T> h(n * n), g(n);
    for (std::size_t k = 0; k < n; ++k)
      for (std::size_t l = 0; l < n; ++l)
        h[k * n + l] = d.d2w[k * n + l] * fv + d.dw[k] * fg[l] + fg[k] * d.dw[l] + d.w * fh[k * n + l];
    for (std::size_t k = 0; k < n; ++k) g[k] = d.dw[k] * fv + d.w * fg[k];
    d.d2w.swap(h);
    d.dw.swap(g);
    d.w *= fv;
  }
  return d;
}

inline SequenceDerivatives policy_weight_derivatives(const Policy& p, const Sequence& y) {
  return weight_derivatives(p.rational_probabilities(), p, y);
}

// grad log pi(b | q) in theta_{q,.}: [a=b] - pi_a;  grad^2: -pi_a ([a=c] - pi_c).
inline void add_log_policy_terms(const Policy& p, const Sequence& y, const SequenceDerivatives& d,
                                 std::vector<Rational>& grad, std::vector<Rational>* hess) {
  auto pi = p.rational_probabilities();
  const int nA = p.n_actions;
  const std::size_t n = d.params.size();
  auto index = [&](int param) {
    return static_cast<std::size_t>(std::lower_bound(d.params.begin(), d.params.end(), param) - d.params.begin());
  };
  grad.assign(n, Rational(0));
  if (hess) hess->assign(n * n, Rational(0));
  for (std::size_t i = 0; i < y.actions.size(); ++i) {
    const int q = d.memory[i], b = y.actions[i];
    for (int a = 0; a < nA; ++a) {
      grad[index(q * nA + a)] += Rational(a == b) - pi[q][a];
      if (hess)
        for (int c = 0; c < nA; ++c)
          (*hess)[index(q * nA + a) * n + index(q * nA + c)] -= pi[q][a] * (Rational(a == c) - pi[q][c]);
    }
  }
}

inline nlohmann::json param_json(const Model& m, const Policy& p, int param) {
  return {{"history", p.history_label(param / m.n_actions(), m)}, {"action", m.actions[param % m.n_actions()]}};
}

}  // namespace apx::proofs

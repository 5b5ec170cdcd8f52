// The derivative carrier a run chooses (EngineOptions::derivatives): a history's policy weight
// carried as a jet of its derivatives in the softmax logits (Derivatives::Jets: mul_factor, the
// leaf term's leaf_contribution), or as the score path's visit-count masses (Derivatives::Score:
// mul_count, leaf_score, then assemble_score), with the policy's factors pi(b | q) in the run's
// arithmetic. step, leaf and finish apply the chosen one. Internal to src/engine/enumeration/.
#pragma once
#include <algorithm>
#include <cstddef>
#include <vector>

#include "apx/common/error.hpp"
#include "apx/engine/engine.hpp"
#include "apx/numbers/arith.hpp"
#include "apx/numbers/mpfi.hpp"
#include "../score_identity.hpp"
#include "jets.hpp"
#include "leaf_term.hpp"
#include "operators.hpp"

namespace apx::engine {

template <class A>
class DerivativeCarrier {
 public:
  using P = typename A::P;
  using R = typename A::R;
  using F = P;
  using JetP = Jet<P>;

  DerivativeCarrier(const Policy& policy, const EngineOptions& o, int actions, const LeafTerm<A>& leaf)
      : p(policy), leaf_(leaf), nA(actions), dim(policy.n_params()), grad(o.gradient || o.hessian), hess(o.hessian),
        score(o.derivatives == Derivatives::Score) {
    build_factors();
  }

  const Policy& p;
  const LeafTerm<A>& leaf_;
  int nA, dim;
  bool grad, hess;  // the weights carry gradient / Hessian jets (or, with score, count masses)
  bool score;       // Derivatives::Score: jets hold visit-count masses (merged mode; tree mode carries none)
  std::vector<std::vector<Factor<P>>> factor;  // [q][a]
  std::vector<std::vector<bool>> allowed;      // pi(a|q) != 0

  // Without derivatives every weight is a nonnegative mass, so a class may hold the hull of
  // the vectors it merges: sum_h m_h f(alpha_h) lies in (sum_h m_h) f(hull) for any f
  // evaluated in interval arithmetic. Merging then needs no exact test (the fingerprint
  // only chooses what to merge). The score path's count masses (P N_i, P N_i N_j) are
  // nonnegative too, and each contribution is linear in them with coefficients that are
  // functions of the vector: the same argument holds entry by entry. Derivative jets have
  // mixed signs: those runs test exactly.
  bool weights_nonnegative() const { return !grad || score; }

  JetP unit() const {
    JetP u;
    u.v = P(1);
    return u;
  }
  // u <- u times pi(b | q), in the chosen carrier.
  void step(JetP& u, int q, int b) const {
    if (score)
      mul_count(u, q, b);
    else
      mul_factor(u, q, b);
  }
  // A leaf class with weight u and leaf vector fv, in the chosen carrier.
  void leaf(const JetP& u, const std::vector<F>& fv, Count sequences, Accumulator<A>& acc) const {
    if (score)
      leaf_score(u, fv, sequences, acc);
    else
      leaf_.leaf_contribution(u, fv, sequences, acc);
  }
  // After the last leaf: the score path's sums into the gradient and the Hessian.
  void finish(Accumulator<A>& acc) const {
    if (score) assemble_score(acc);
  }

  // The score path's weight of a class of histories h, as a jet over the labels i = q * |A| + a:
  // v = sum_h w_h, g_i = sum_h w_h N_i(h), h_ij = sum_h w_h N_i(h) N_j(h) (score_tree.hpp's
  // sums, carried forward for merged mode). One more step with label j and factor pi:
  //   h' = pi (h + e_j g^T + g e_j^T + v e_j e_j^T),  g' = pi (g + v e_j),  v' = pi v.
  void mul_count(JetP& u, int q, int b) const {
    const P& pi = factor[q][b].v;
    if (grad) {
      const int label = q * nA + b;
      auto it = std::lower_bound(u.sup.begin(), u.sup.end(), label);
      if (it == u.sup.end() || *it != label) {
        std::vector<int> sup = u.sup;
        sup.push_back(label);
        std::sort(sup.begin(), sup.end());
        jet_extend(u, sup, hess);
        it = std::lower_bound(u.sup.begin(), u.sup.end(), label);
      }
      const std::size_t j = static_cast<std::size_t>(it - u.sup.begin()), n = u.sup.size();
      if (hess) {
        for (std::size_t i = 0; i < n; ++i) {
          u.h[j * n + i] += u.g[i];
          u.h[i * n + j] += u.g[i];
        }
        u.h[j * n + j] += u.v;
        for (auto& x : u.h) x *= pi;
      }
      u.g[j] += u.v;
      for (auto& x : u.g) x *= pi;
    }
    u.v *= pi;
  }

  // The score path's leaf: a class with count jet u and leaf vector fv adds Phi = u.v phi1 to H's
  // sum, phi1 g_i to A_i (acc.hg) and phi1 h_ij to B_ij (acc.hh, full), phi1 = sum_k f_k log r_k.
  void leaf_score(const JetP& u, const std::vector<F>& fv, Count sequences, Accumulator<A>& acc) const {
    acc.sequences += sequences;
    R phi1(0);
    leaf_.add_leaf_value(phi1, P(1), fv);
    A::add_mul(acc.hv, u.v, phi1);
    if (!grad) return;
    const std::vector<int>& L = u.sup;
    const std::size_t n = L.size(), D = static_cast<std::size_t>(dim);
    for (std::size_t i = 0; i < n; ++i)
      if (!A::is_zero(u.g[i])) A::add_mul(acc.hg[L[i]], u.g[i], phi1);
    if (hess)
      for (std::size_t i = 0; i < n; ++i)
        for (std::size_t k = 0; k < n; ++k)
          if (!A::is_zero(u.h[i * n + k])) A::add_mul(acc.hh[L[i] * D + L[k]], u.h[i * n + k], phi1);
  }

  // The gradient and the Hessian (upper triangle) of sum_y Phi from A_i = sum_y Phi N_i (in
  // hg) and B_ij = sum_y Phi N_i N_j (full, in hh), in place (score_identity.hpp).
  void assemble_score(Accumulator<A>& acc) const {
    if (!grad) return;
    std::vector<R> pi(static_cast<std::size_t>(dim));
    for (int q = 0; q < p.n_memory(); ++q)
      for (int a = 0; a < nA; ++a) pi[static_cast<std::size_t>(q) * nA + a] = A::to_r(factor[q][a].v);
    score_derivatives(pi, nA, acc.hg, hess ? &acc.hh : nullptr);
  }

  // u <- u * pi(b | q), by the product rule (new values use the old gradient).
  void mul_factor(JetP& u, int q, int b) const {
    const Factor<P>& f = factor[q][b];
    const int base = q * nA;
    if (grad) {
      auto it = std::lower_bound(u.sup.begin(), u.sup.end(), base);
      if (it == u.sup.end() || *it != base) {
        std::vector<int> sup = u.sup;
        for (int a = 0; a < nA; ++a) sup.push_back(base + a);
        std::sort(sup.begin(), sup.end());
        jet_extend(u, sup, hess);
        it = std::lower_bound(u.sup.begin(), u.sup.end(), base);
      }
      const std::size_t b0 = static_cast<std::size_t>(it - u.sup.begin());  // row q's block: b0 .. b0+nA-1
      const std::size_t n = u.sup.size();
      if (hess) {
        for (auto& x : u.h) x *= f.v;
        for (std::size_t i = 0; i < n; ++i) {
          if (A::is_zero(u.g[i])) continue;
          for (int a = 0; a < nA; ++a) {
            NumberTraits<P>::fma_into(u.h[i * n + b0 + a], u.g[i], f.g[a]);
            NumberTraits<P>::fma_into(u.h[(b0 + a) * n + i], u.g[i], f.g[a]);
          }
        }
        for (int a = 0; a < nA; ++a)
          for (int c = 0; c < nA; ++c) NumberTraits<P>::fma_into(u.h[(b0 + a) * n + b0 + c], u.v, f.h[a * nA + c]);
      }
      for (auto& x : u.g) x *= f.v;
      for (int a = 0; a < nA; ++a) NumberTraits<P>::fma_into(u.g[b0 + a], u.v, f.g[a]);
    }
    u.v *= f.v;
  }

 private:
  void build_factors() {
    int nQ = p.n_memory();
    std::vector<std::vector<P>> pi(nQ, std::vector<P>(nA));
    if (p.has_rational_probabilities()) {
      auto q = p.rational_probabilities();
      for (int s = 0; s < nQ; ++s)
        for (int a = 0; a < nA; ++a) pi[s][a] = A::from_q(q[s][a]);
    } else if constexpr (A::kind == Arithmetic::Exact) {
      throw InputError(p.file, "/parameterization",
                       "exact arithmetic needs rational probabilities, but softmax of these logits is irrational",
                       "use {arithmetic interval} (certified) or give probabilities");
    } else {
      // Softmax enclosed in MPFI at a generous precision, then rounded outward into P.
      for (int s = 0; s < nQ; ++s) {
        std::vector<Mpfi> e(nA);
        Mpfi sum = 0;
        for (int a = 0; a < nA; ++a) {
          e[a] = boost::multiprecision::exp(mpfi_of(p.values[s][a]));
          sum += e[a];
        }
        for (int a = 0; a < nA; ++a) {
          Mpfi v = e[a] / sum;
          pi[s][a] = NumberTraits<P>::from_mpfi(v);
        }
      }
    }
    factor.assign(nQ, std::vector<Factor<P>>(nA));
    allowed.assign(nQ, std::vector<bool>(nA));
    for (int s = 0; s < nQ; ++s)
      for (int b = 0; b < nA; ++b) {
        Factor<P>& f = factor[s][b];
        const auto& r = pi[s];
        f.v = r[b];
        allowed[s][b] = !A::is_zero(r[b]);
        f.g.assign(nA, P(0));
        f.h.assign(static_cast<std::size_t>(nA) * nA, P(0));
        for (int a = 0; a < nA; ++a) f.g[a] = r[b] * (P(a == b ? 1 : 0) - r[a]);
        for (int a = 0; a < nA; ++a)
          for (int c = 0; c < nA; ++c)
            f.h[a * nA + c] = r[b] * (P(a == b ? 1 : 0) - r[a]) * (P(b == c ? 1 : 0) - r[c]) - r[b] * r[c] * (P(a == c ? 1 : 0) - r[a]);
      }
  }
};

}  // namespace apx::engine

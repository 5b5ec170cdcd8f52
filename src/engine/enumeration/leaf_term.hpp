// The leaf term, where H(S0 | Y) is computed: a leaf (a history y of T + 1 observations, or a
// class of histories with proportional futures) adds sum_k P(s0_k, y) log P(s0_k | y) to H's
// sum, with its derivatives when its weight carries jets (leaf_contribution), or as the scalar
// Phi(y) of the score path (add_leaf_value). The result's sign and base are result.hpp's.
// Internal to src/engine/enumeration/.
#pragma once
#include <cstddef>
#include <vector>

#include "apx/numbers/arith.hpp"
#include "enumeration_count.hpp"
#include "jets.hpp"
#include "operators.hpp"

namespace apx::engine {

template <class A>
class LeafTerm {
 public:
  using P = typename A::P;
  using R = typename A::R;
  using F = P;
  using FT = NumberTraits<F>;
  using JetP = Jet<P>;

  // S initial states, dim parameters, the logarithms' MPFI bits; grad / hess: the derivatives
  // the jets carry.
  LeafTerm(int initial_states, int parameters, int log_bits, bool gradient, bool hessian)
      : S(initial_states), dim(parameters), bits(log_bits), grad(gradient), hess(hessian) {}

  // The definition of H, differentiated as jets. u is the policy weight of the history (or a
  // class of histories with proportional futures), f the emission-side factor per s0, so
  // P(s0_k, y) = u * f_k and P(y) = u * sum_k f_k. Adds sum_k P log(P / P(y)) and its derivatives.
  // With `shared` set, leaves with the same weight jet u (the observations after one action)
  // add their sum_k f_k log r_k there, and add_log_terms(u, *shared) is applied once for all.
  void leaf_contribution(const JetP& u, const std::vector<F>& fv, Count sequences, Accumulator<A>& acc,
                         R* shared = nullptr) const {
    acc.sequences += sequences;
    // Scratch reused across leaves: allocating n^2 numbers per leaf cost more than the arithmetic.
    thread_local std::vector<P> f, pyg, rg, lg, lh;
    f.resize(S);
    P fy(0);
    for (int k = 0; k < S; ++k) {
      f[k] = fv[k];
      fy += f[k];
    }
    const std::vector<int>& L = u.sup;
    const std::size_t n = grad ? L.size() : 0, D = static_cast<std::size_t>(dim);
    const std::vector<P>& ug = u.g;
    const std::vector<P>& uh = u.h;
    const P pyv = u.v * fy;
    pyg.resize(n);
    rg.resize(n);
    lg.resize(n);
    if (lh.size() < uh.size()) lh.resize(uh.size());
    bool pyg_ready = false;  // P(y)' = u' f_y, needed only when the posterior's derivative is not 0
    // sum_k f_k log r_k multiplies u's gradient and Hessian in the pk' log r and pk'' log r terms
    // (distributivity: sum_k (u' f_k) log r_k = u' sum_k f_k log r_k), so they cost n and n^2
    // per leaf, not per s0.
    R flogr(0);
    for (int k = 0; k < S; ++k) {
      if (FT::is_zero(fv[k])) continue;  // P(s0, y) = 0 identically: no term
      // P(s0_k, y) as a jet: u times the constant f_k
      const P pkv = u.v * f[k];
      // r = P(s0|y) = pk / py as a jet, from pk = r * py by the product rule
      const P rv = f[k] / fy;  // = pk / py without u's width entering twice
      const R logr = A::log(rv, bits);
      A::add_mul(acc.hv, pkv, logr);
      if (!grad) continue;
      A::add_mul(flogr, f[k], logr);
      // r' = (pk' - r py') / py, with pk' = u' f_k and py' = u' f_y: r' = u' (f_k - r f_y) / py
      const P d = f[k] - rv * fy;
      const bool d0 = A::is_zero(d);
      bool rg0 = true;
      for (std::size_t i = 0; i < n; ++i) {
        if (d0)
          rg[i] = 0;
        else
          rg[i] = ug[i] * d / pyv;
        lg[i] = rg[i] / rv;  // (log r)' = r' / r
        rg0 = rg0 && A::is_zero(rg[i]);
      }
      // r'' = (u'' (f_k - r f_y) - r' py'^T - py' r'^T) / py;  (log r)'' = r'' / r - (log r)' (log r)'^T
      if (hess && !(d0 && rg0) && !pyg_ready) {
        for (std::size_t i = 0; i < n; ++i) pyg[i] = ug[i] * fy;
        pyg_ready = true;
      }
      if (hess && !(d0 && rg0))
        for (std::size_t i = 0; i < n; ++i)
          for (std::size_t j = i; j < n; ++j) {
            P rh = (uh[i * n + j] * d - rg[i] * pyg[j] - pyg[i] * rg[j]) / pyv;
            lh[i * n + j] = rh / rv - lg[i] * lg[j];
          }
      // (pk log r)' = pk' log r + pk (log r)';  '' = pk'' log r + pk' (log r)'^T + (log r)' pk'^T + pk (log r)''
      if (!rg0)
        for (std::size_t i = 0; i < n; ++i) NumberTraits<P>::fma_into(acc.pg[L[i]], pkv, lg[i]);
      if (hess && !(d0 && rg0))
        for (std::size_t i = 0; i < n; ++i)
          for (std::size_t j = i; j < n; ++j)  // upper triangle; mirrored in run()
            acc.ph[L[i] * D + L[j]] += ug[i] * f[k] * lg[j] + lg[i] * ug[j] * f[k] + pkv * lh[i * n + j];
    }
    if (shared)
      *shared += flogr;
    else
      add_log_terms(u, flogr, acc);
  }

  // phi += sum_k P(s0_k, y) log P(s0_k | y) for the scalar weight w of the history (the score
  // path's Phi(y)); fv as in leaf_contribution.
  void add_leaf_value(R& phi, const P& w, const std::vector<F>& fv) const {
    // per-thread scratch (an MPFI or rational temporary costs allocations per term), each
    // assigned from this run's values first, so that it carries this run's precision
    thread_local P fy, q, wk;
    thread_local R l;
    fy = fv[0];
    for (int k = 1; k < S; ++k) fy += fv[k];
    for (int k = 0; k < S; ++k) {
      if (FT::is_zero(fv[k])) continue;
      q = fv[k];
      q /= fy;
      wk = w;
      wk *= fv[k];
      A::log_into(l, q, bits);
      A::add_mul(phi, wk, l);
    }
  }

  // acc += u' * flogr and u'' * flogr (upper triangle): the pk' log r and pk'' log r terms.
  void add_log_terms(const JetP& u, const R& flogr, Accumulator<A>& acc) const {
    if (!grad) return;
    const std::vector<int>& L = u.sup;
    const std::size_t n = L.size(), D = static_cast<std::size_t>(dim);
    for (std::size_t i = 0; i < n; ++i)
      if (!A::is_zero(u.g[i])) A::add_mul(acc.hg[L[i]], u.g[i], flogr);
    if (hess)
      for (std::size_t i = 0; i < n; ++i)
        for (std::size_t j = i; j < n; ++j)
          if (!A::is_zero(u.h[i * n + j])) A::add_mul(acc.hh[L[i] * D + L[j]], u.h[i * n + j], flogr);
  }

 private:
  int S, dim, bits;
  bool grad, hess;
};

}  // namespace apx::engine

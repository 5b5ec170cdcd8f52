// The jets: a history's policy weight with its gradient and
// Hessian in the softmax logits, stored over the logits it has touched, and the policy's
// factors as jets. Internal to src/engine/enumeration/.
#pragma once
#include <algorithm>
#include <cstdint>
#include <type_traits>
#include <vector>

#include "apx/numbers/arith.hpp"
#include "apx/numbers/mpfi.hpp"

namespace apx::engine {

// ---- jets: a value with its gradient and Hessian in the softmax logits ----
// A history touches the logits of the memory states it visits only, so its derivatives are
// stored compactly over `sup`, the sorted list of parameters that may be nonzero:
// g[i] = d/dtheta_{sup[i]}, h[i*n+j] = d2/dtheta_{sup[i]} dtheta_{sup[j]}, n = sup.size().
template <class P>
struct Jet {
  P v;
  std::vector<int> sup;
  std::vector<P> g, h;  // h stays empty unless the Hessian is wanted
};

template <class P>
void jet_scale(Jet<P>& u, const P& s) {
  u.v *= s;
  for (auto& x : u.g) x *= s;
  for (auto& x : u.h) x *= s;
}

// x = 0 at the precision numbers are created with now (MpfiPrecision), keeping x's limbs when
// its precision is that already.
template <class P>
void zero_at_working_precision(P& x) {
  if constexpr (std::is_same_v<P, Mpfi>) {
    const auto want = static_cast<mpfr_prec_t>(mpfi_default_bits());
    if (mpfi_get_prec(x.backend().data()) != want) mpfi_set_prec(x.backend().data(), want);
    mpfi_set_si(x.backend().data(), 0);
  } else {
    x = 0;
  }
}

// Re-lays u over a superset of its support, with zeros at the new parameters.
template <class P>
void jet_extend(Jet<P>& u, const std::vector<int>& sup, bool hess) {
  const std::size_t n = u.sup.size(), m = sup.size();
  std::vector<std::size_t> pos(n);
  for (std::size_t i = 0, k = 0; i < n; ++i) {
    while (sup[k] != u.sup[i]) ++k;
    pos[i] = k;
  }
  // Spare buffers keep their numbers' limbs between calls: zeroing reuses them (at the run's
  // precision: a buffer left by an earlier run at other bits must not carry those into this one,
  // or the result would depend on which thread ran what before).
  thread_local std::vector<P> g, h;
  g.resize(m);
  for (auto& x : g) zero_at_working_precision(x);
  h.resize(hess ? m * m : 0);
  for (auto& x : h) zero_at_working_precision(x);
  for (std::size_t i = 0; i < n; ++i) {
    std::swap(g[pos[i]], u.g[i]);
    if (hess)
      for (std::size_t j = 0; j < n; ++j) std::swap(h[pos[i] * m + pos[j]], u.h[i * n + j]);
  }
  u.sup = sup;
  u.g.swap(g);
  u.h.swap(h);
}

// u += s * w (s a scalar), over the union of the supports.
template <class P>
void jet_axpy(Jet<P>& u, const Jet<P>& w, const P& s, bool hess) {
  NumberTraits<P>::fma_into(u.v, w.v, s);
  if (w.sup != u.sup) {
    std::vector<int> uni;
    std::set_union(u.sup.begin(), u.sup.end(), w.sup.begin(), w.sup.end(), std::back_inserter(uni));
    if (uni != u.sup) jet_extend(u, uni, hess);
  }
  const std::size_t n = w.sup.size(), m = u.sup.size();
  std::vector<std::size_t> pos(n);
  for (std::size_t i = 0, k = 0; i < n; ++i) {
    while (u.sup[k] != w.sup[i]) ++k;
    pos[i] = k;
  }
  for (std::size_t i = 0; i < n; ++i) {
    NumberTraits<P>::fma_into(u.g[pos[i]], w.g[i], s);
    if (hess)
      for (std::size_t j = 0; j < n; ++j) NumberTraits<P>::fma_into(u.h[pos[i] * m + pos[j]], w.h[i * n + j], s);
  }
}


// pi(b | q) as a function of row q's logits: value, d/dtheta_{q,a}, d2/dtheta_{q,a} dtheta_{q,c}.
template <class P>
struct Factor {
  P v;
  std::vector<P> g;  // nA
  std::vector<P> h;  // nA * nA
};

}  // namespace apx::engine

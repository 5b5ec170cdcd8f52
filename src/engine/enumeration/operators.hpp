// What a run sums and steps with: the accumulator of H's sums and their derivatives, and the
// model's observable operators in the run's arithmetic. Internal to src/engine/enumeration/.
#pragma once
#include <algorithm>
#include <cstdint>
#include <type_traits>
#include <vector>

#include "apx/numbers/arith.hpp"
#include "apx/numbers/mpfi.hpp"
#include "apx/model/model.hpp"
#include "jets.hpp"

namespace apx::engine {

template <class A>
struct Accumulator {
  using P = typename A::P;
  using R = typename A::R;
  // sum_{y,s0} P(s0,y) log r(s0|y) and its derivatives, split into the parts multiplied by
  // the enclosed logarithm (R) and the parts free of it (P: exact in exact arithmetic).
  R hv{0};
  std::vector<R> hg, hh;
  std::vector<P> pg, ph;
  Count sequences = 0;
  void init(int D, bool grad, bool hess) {
    if (grad) {
      hg.assign(D, R(0));
      pg.assign(D, P(0));
    }
    if (hess) {
      hh.assign(static_cast<std::size_t>(D) * D, R(0));
      ph.assign(static_cast<std::size_t>(D) * D, P(0));
    }
  }
  // Every sum back to 0 in place (its numbers keep their limbs and this run's precision).
  void zero() {
    hv = 0;
    for (auto& x : hg) x = 0;
    for (auto& x : pg) x = 0;
    for (auto& x : hh) x = 0;
    for (auto& x : ph) x = 0;
    sequences = 0;
  }
  void add(const Accumulator& o) {
    hv += o.hv;
    for (std::size_t i = 0; i < hg.size(); ++i) hg[i] += o.hg[i], pg[i] += o.pg[i];
    for (std::size_t i = 0; i < hh.size(); ++i) hh[i] += o.hh[i], ph[i] += o.ph[i];
    sequences += o.sequences;
  }
};


// The model's observable operators in one number type T: column j of A_{o|a} as
// (i, P(i|j) E(o|j,a)) for the nonzero entries, and the emission rows E(o|j,a).
template <class T>
struct Operators {
  using TT = NumberTraits<T>;
  int N = 0, S = 0, nO = 0;
  std::vector<std::vector<std::vector<std::pair<int, T>>>> op;  // [a*nO+o][j]
  std::vector<std::vector<T>> emit;                              // [a*nO+o][j]
  std::vector<T> initial;                                        // [k*N+s]: mu0(s) at s = S0_k
  T zero = TT::from_rational(Rational(0));                       // at the run's precision

  explicit Operators(const Model& m) : N(m.n_states()), S(static_cast<int>(m.initial_support.size())), nO(m.n_obs()) {
    const int nA = m.n_actions();
    op.assign(static_cast<std::size_t>(nA) * nO, std::vector<std::vector<std::pair<int, T>>>(N));
    emit.assign(static_cast<std::size_t>(nA) * nO, std::vector<T>(N, TT::from_rational(Rational(0))));
    const SparseTransitions<Rational> trans = sparse_transitions(m, [](const Rational& p) { return p; });
    for (int a = 0; a < nA; ++a)
      for (int o = 0; o < nO; ++o)
        for (int j = 0; j < N; ++j) {
          const Rational& e = m.emission[j][a][o];
          emit[a * nO + o][j] = TT::from_rational(e);
          if (e == 0) continue;
          for (const auto& [i, p] : trans[m.transition_index(a)][j])
            op[a * nO + o][j].emplace_back(i, TT::from_rational(Rational(e * p)));
        }
    initial.assign(static_cast<std::size_t>(S) * N, TT::from_rational(Rational(0)));
    for (int k = 0; k < S; ++k) initial[k * N + m.initial_support[k]] = TT::from_rational(m.initial[m.initial_support[k]]);
  }

  // alpha' = A_{o|a} alpha for each s0 block; returns false when it is all zero.
  bool step(const std::vector<T>& alpha, int a, int o, std::vector<T>& out) const {
    out.assign(alpha.size(), zero);
    bool any = false;
    const auto& cols = op[a * nO + o];
    for (int k = 0; k < S; ++k)
      for (int j = 0; j < N; ++j) {
        const T& x = alpha[k * N + j];
        if (TT::is_zero(x)) continue;
        for (const auto& [i, c] : cols[j]) {
          TT::fma_into(out[k * N + i], c, x);
          any = true;
        }
      }
    return any;
  }

  // f_k = P(s0_k, o_{0:T} | a_{0:T}) up to the history's scale: the last emission, no transition.
  bool leaf_vector(const std::vector<T>& alpha, int a, int o, std::vector<T>& f) const {
    f.assign(S, zero);
    bool any = false;
    const auto& e = emit[a * nO + o];
    for (int k = 0; k < S; ++k)
      for (int j = 0; j < N; ++j) {
        const T& x = alpha[k * N + j];
        if (TT::is_zero(x) || TT::is_zero(e[j])) continue;
        TT::fma_into(f[k], e[j], x);
        any = true;
      }
    return any;
  }
};

}  // namespace apx::engine

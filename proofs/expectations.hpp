// Expectations over y ~ M_theta for Theorem 1 and Theorem 2, in certified MPFI arithmetic
// (natural logarithms), each term from its definition: P_theta(y) and P_theta(s0, y) as sums
// over state paths, derivatives by the product rule (gradients.hpp). The other side of these
// claims is apx's engine, which differentiates the definition of H directly.
#pragma once
#include "apx/engine.hpp"
#include "gradients.hpp"

namespace apx::proofs {

struct SequenceTerms {
  Sequence y;
  Rational py;                        // P_theta(y)
  std::vector<Rational> posterior;    // P_theta(s0 | y) over S_0
  Mpfi entropy;                       // H(S0 | Y = y), nats
  SequenceDerivatives d;              // of W = prod pi; P_theta(y) = W * F
  Rational fy;                        // F
};

// Every y in Y_theta at the case's horizon.
inline std::vector<SequenceTerms> sequence_terms(const CheckCase& c) {
  std::vector<SequenceTerms> out;
  for (const Sequence& y : all_sequences(c.model, c.horizon)) {
    SequenceTerms t;
    t.py = joint_by_paths(c.model, c.policy, y);
    if (t.py == 0) continue;
    t.y = y;
    t.d = policy_weight_derivatives(c.policy, y);
    t.fy = open_loop_by_paths(c.model, y);
    t.entropy = 0;
    for (int s0 : c.model.initial_support) {
      Rational post = c.model.initial[s0] * joint_by_paths(c.model, c.policy, y, s0) / t.py;
      t.posterior.push_back(post);
      if (post != 0) t.entropy -= mpfi_of(post) * log_enclosure_cached(post);
    }
    out.push_back(std::move(t));
  }
  return out;
}

// The engine's answer for the case, in nats, exact arithmetic, tree mode.
inline EngineResult engine_result(const CheckCase& c, bool hessian) {
  EngineOptions o;
  o.horizon = c.horizon;
  o.arithmetic = Arithmetic::Exact;
  o.mode = Mode::Tree;
  o.threads = 1;
  o.hessian = hessian;
  o.log2 = false;
  return evaluate(c.model, c.policy, o);
}

// Position of parameter `param` in d.params, or -1.
inline int local_index(const SequenceDerivatives& d, int param) {
  auto it = std::lower_bound(d.params.begin(), d.params.end(), param);
  return it != d.params.end() && *it == param ? static_cast<int>(it - d.params.begin()) : -1;
}

}  // namespace apx::proofs

namespace apx::proofs {

// For each y in Y_theta and s0 with P_theta(s0, y) > 0: the joint, the posterior and P_theta(y)
// with their gradients on y's parameters (product rule on the path sums, quotient rule).
struct PosteriorTerm {
  const SequenceTerms* seq;
  int s0;
  Rational joint, post;
  std::vector<Rational> djoint, dpost, dpy;
};

inline std::vector<PosteriorTerm> posterior_terms(const CheckCase& c, const std::vector<SequenceTerms>& terms) {
  std::vector<PosteriorTerm> out;
  for (const auto& t : terms)
    for (std::size_t j = 0; j < t.posterior.size(); ++j) {
      if (t.posterior[j] == 0) continue;
      int s0 = c.model.initial_support[j];
      PosteriorTerm p{&t, s0, t.posterior[j] * t.py, t.posterior[j], {}, {}, {}};
      Rational f = open_loop_by_paths(c.model, t.y, s0), mu = c.model.initial[s0];
      for (std::size_t k = 0; k < t.d.params.size(); ++k) {
        p.djoint.push_back(mu * t.d.dw[k] * f);
        p.dpy.push_back(t.d.dw[k] * t.fy);
        p.dpost.push_back((p.djoint[k] * t.py - p.joint * p.dpy[k]) / (t.py * t.py));
      }
      out.push_back(std::move(p));
    }
  return out;
}

// Compares the engine's gradient with -sum over the posterior terms of term(p, k), per logit.
inline void compare_gradient_sum(const CheckCase& c, const std::function<bool(IntervalComparison&&)>& emit,
                                 const std::function<Mpfi(const PosteriorTerm&, std::size_t k)>& term) {
  set_mpfi_precision(128);
  EngineResult r = engine_result(c, false);
  auto terms = sequence_terms(c);
  auto post = posterior_terms(c, terms);
  for (int i = 0; i < c.policy.n_params(); ++i) {
    Mpfi rhs = 0;
    for (const auto& p : post) {
      int k = local_index(p.seq->d, i);
      if (k >= 0) rhs -= term(p, static_cast<std::size_t>(k));
    }
    if (!emit(IntervalComparison{{{"theta", param_json(c.model, c.policy, i)}}, mpfi_of(r.gradient[i]), rhs})) return;
  }
}

}  // namespace apx::proofs

namespace apx::proofs {
// max(a, b) for intervals: [max(a.lo, b.lo), max(a.hi, b.hi)] (exact on the endpoints).
inline Mpfi interval_max(const Mpfi& a, const Mpfi& b) {
  Mpfi r = a;
  mpfr_max(&r.backend().data()->left, &a.backend().data()->left, &b.backend().data()->left, MPFR_RNDD);
  mpfr_max(&r.backend().data()->right, &a.backend().data()->right, &b.backend().data()->right, MPFR_RNDU);
  return r;
}
}  // namespace apx::proofs

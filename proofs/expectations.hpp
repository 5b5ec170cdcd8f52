// Expectations over y ~ M_theta for Theorem 1 and Theorem 2, in certified MPFI arithmetic
// (natural logarithms), each term from its definition: P_theta(y) and P_theta(s0, y) as sums
// over state paths, derivatives by the product rule (gradients.hpp). The other side of these
// claims is apx's engine, which differentiates the definition of H directly.
#pragma once
#include "apx/engine/engine.hpp"
#include "gradients.hpp"

namespace apx::proofs {

// The policy's probabilities as certified enclosures: exact for rational probabilities, and
// for logits pi(a | q) = 1 / sum_b exp(theta_{q,b} - theta_{q,a}) (not the engine's
// exp / sum form), in MPFI at the current precision.
inline std::vector<std::vector<Mpfi>> certified_probabilities(const Policy& p) {
  std::vector<std::vector<Mpfi>> pi(p.values.size());
  if (p.has_rational_probabilities()) {
    auto r = p.rational_probabilities();
    for (std::size_t q = 0; q < r.size(); ++q)
      for (const auto& x : r[q]) pi[q].push_back(mpfi_of(x));
    return pi;
  }
  for (std::size_t q = 0; q < p.values.size(); ++q)
    for (std::size_t a = 0; a < p.values[q].size(); ++a) {
      Mpfi sum = 0;
      for (std::size_t b = 0; b < p.values[q].size(); ++b)
        sum += exp(mpfi_of(Rational(p.values[q][b] - p.values[q][a])));
      pi[q].push_back(Mpfi(1) / sum);
    }
  return pi;
}

// Whether pi(a | q) > 0: logits give positive probabilities; rational ones may be 0.
inline bool policy_positive(const Policy& p, int q, int a) {
  return p.param == Parameterization::Logits || p.values[q][a] != 0;
}

struct SequenceTerms {
  Sequence y;
  Mpfi py;                            // P_theta(y) = W F
  std::vector<Rational> posterior;    // P_theta(s0 | y) over S_0 = mu0(s0) F(s0) / F: no theta
  Mpfi entropy;                       // H(S0 | Y = y), nats
  SequenceDerivativesT<Mpfi> d;       // of W = prod pi
  Rational fy;                        // F = P(o_{0:t} | a_{0:t}), the model's path sum
};

// Every y in Y_theta at the case's horizon, in MPFI at 128 bits. P_theta(s0, y) factors as
// mu0(s0) W(y) F(s0, y): W the product of the policy's factors along y, F the path sum of the
// model's factors; y is in Y_theta when both are positive.
inline std::vector<SequenceTerms> sequence_terms(const CheckCase& c) {
  const MpfiPrecision precision(kClaimPrecisionBits);
  const auto pi = certified_probabilities(c.policy);
  std::vector<SequenceTerms> out;
  for (const Sequence& y : all_sequences(c.model, c.horizon)) {
    SequenceTerms t;
    t.fy = open_loop_by_paths(c.model, y);
    if (t.fy == 0) continue;
    t.d = weight_derivatives(pi, c.policy, y);
    bool positive = true;
    for (std::size_t i = 0; i < y.actions.size(); ++i) positive = positive && policy_positive(c.policy, t.d.memory[i], y.actions[i]);
    if (!positive) continue;
    t.y = y;
    t.py = t.d.w * mpfi_of(t.fy);
    t.entropy = 0;
    for (int s0 : c.model.initial_support) {
      Rational post = c.model.initial[s0] * open_loop_by_paths(c.model, y, s0) / t.fy;
      t.posterior.push_back(post);
      if (post != 0) t.entropy -= mpfi_of(post) * log_enclosure(post, kClaimPrecisionBits);
    }
    out.push_back(std::move(t));
  }
  return out;
}

// The engine's answer for the case, in nats, tree mode, derivatives by jets: exact arithmetic
// for rational probabilities, certified intervals (MPFI, 128 bits) for logits.
inline EngineResult engine_result(const CheckCase& c, bool hessian) {
  EngineOptions o;
  o.horizon = c.horizon;
  o.arithmetic = c.policy.has_rational_probabilities() ? Arithmetic::Exact : Arithmetic::Interval;
  o.precision_bits = 128;
  o.mode = Mode::Tree;
  o.threads = 1;
  o.hessian = hessian;
  o.log2 = false;
  o.derivatives = Derivatives::Jets;  // the independent reference: no identity of the paper
  EngineResult r = evaluate(c.model, c.policy, o);
  const MpfiPrecision precision(kClaimPrecisionBits);
  return r;
}

// Position of parameter `param` in d.params, or -1.
template <class T>
int local_index(const SequenceDerivativesT<T>& d, int param) {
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
  Mpfi joint;
  Rational post;
  std::vector<Mpfi> djoint, dpost, dpy;
};

inline std::vector<PosteriorTerm> posterior_terms(const CheckCase& c, const std::vector<SequenceTerms>& terms) {
  std::vector<PosteriorTerm> out;
  for (const auto& t : terms)
    for (std::size_t j = 0; j < t.posterior.size(); ++j) {
      if (t.posterior[j] == 0) continue;
      int s0 = c.model.initial_support[j];
      PosteriorTerm p{&t, s0, mpfi_of(t.posterior[j]) * t.py, t.posterior[j], {}, {}, {}};
      Mpfi f = mpfi_of(open_loop_by_paths(c.model, t.y, s0)), mu = mpfi_of(c.model.initial[s0]), fy = mpfi_of(t.fy);
      for (std::size_t k = 0; k < t.d.params.size(); ++k) {
        p.djoint.push_back(mu * t.d.dw[k] * f);
        p.dpy.push_back(t.d.dw[k] * fy);
        p.dpost.push_back((p.djoint[k] * t.py - p.joint * p.dpy[k]) / (t.py * t.py));
      }
      out.push_back(std::move(p));
    }
  return out;
}

// Compares the engine's gradient with -sum over the posterior terms of term(p, k), per logit.
inline void compare_gradient_sum(const CheckCase& c, const std::function<bool(IntervalComparison&&)>& emit,
                                 const std::function<Mpfi(const PosteriorTerm&, std::size_t k)>& term) {
  const MpfiPrecision precision(kClaimPrecisionBits);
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

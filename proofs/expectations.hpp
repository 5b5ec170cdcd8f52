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

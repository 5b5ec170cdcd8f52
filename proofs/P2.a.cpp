// P2.a (Proposition 2, eq. matrix_operation):
//   P(o_{0:t} | a_{0:t}) = 1_N^T A_{o_t|a_t} ... A_{o_0|a_0} mu_0,  A_{o|a} = T diag(O^a[o, 1..N]).
// Left side: the definition, a sum over every state path s_{0:t} (apx::open_loop_by_paths).
// Right side: the printed matrix product, in exact rational Eigen matrices, with the paper's
// column-stochastic T[i, j] = P(X_{t+1} = i | X_t = j).
// Cases: the embedded models and the random family, every (a_{0:t}, o_{0:t}) up to the horizon.
// Scope: also checked on general POMDPs (P(s'|s, a)): T read as the action's T_a, so A_{o|a} = T_a diag(O^a[o, .]).
#include "observable_operators.hpp"

namespace apx::proofs {
namespace {
const RegisterRationalClaim kP2a(RationalClaim{
    "P2.a", "P(o_{0:t} | a_{0:t}) is the observable-operator product applied to mu_0",
    "P(o_{0:t} | a_{0:t}) = 1_N^T A_{o_t|a_t} ... A_{o_0|a_0} mu_0",
    "left: sum over state paths; right: the matrix product in exact rationals", false,
    [](const CheckCase& c, const std::function<bool(Comparison&&)>& emit) {
      for (int t = 0; t <= c.horizon; ++t)
        for (const Sequence& y : all_sequences(c.model, t)) {
          Comparison cmp{sequence_json(c.model, y), open_loop_by_paths(c.model, y),
                         operator_product(c.model, y, initial_vector(c.model))};
          if (!emit(std::move(cmp))) return;
        }
    }}, ClaimScope::AlsoGeneral);
}  // namespace
}  // namespace apx::proofs

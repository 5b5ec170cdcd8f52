// P2.b (Proposition 2, eq. matrix_operation_s0):
//   P(o_{0:t} | a_{0:t}, s0) = 1_N^T A_{o_t|a_t} ... A_{o_0|a_0} 1_{s0}.
// Left side: the sum over state paths started at s0; right side: the matrix product on the
// one-hot vector. Cases: every s0 in S_0, every sequence up to the horizon.
// Scope: also checked on general POMDPs (P(s'|s, a)): T read as the action's T_a, so A_{o|a} = T_a diag(O^a[o, .]).
#include "observable_operators.hpp"

namespace apx::proofs {
namespace {
const RegisterRationalClaim kP2b(RationalClaim{
    "P2.b", "P(o_{0:t} | a_{0:t}, s0) is the observable-operator product applied to 1_{s0}",
    "P(o_{0:t} | a_{0:t}, s0) = 1_N^T A_{o_t|a_t} ... A_{o_0|a_0} 1_{s0}",
    "left: sum over state paths from s0; right: the matrix product in exact rationals", false,
    [](const CheckCase& c, const std::function<bool(Comparison&&)>& emit) {
      for (int t = 0; t <= c.horizon; ++t)
        for (const Sequence& y : all_sequences(c.model, t))
          for (int s0 : c.model.initial_support) {
            RationalVector one = RationalVector::Zero(c.model.n_states());
            one(s0) = 1;
            nlohmann::json where = sequence_json(c.model, y);
            where["s0"] = c.model.states[s0];
            Comparison cmp{where, open_loop_by_paths(c.model, y, s0), operator_product(c.model, y, one)};
            if (!emit(std::move(cmp))) return;
          }
    }}, ClaimScope::AlsoGeneral);
}  // namespace
}  // namespace apx::proofs

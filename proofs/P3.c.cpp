// P3.c (proof of Proposition 3, eq. prob-observation-i-cond):
//   P(o_i | a_{0:i}, o_{0:i-1}) = P(o_{0:i} | a_{0:i}) / P(o_{0:i-1} | a_{0:i-1}).
// Left: the state filter sum_s E(o_i | s, a_i) P(s_i = s | past). Right: the ratio of the
// open-loop probabilities, each a sum over state paths.
// Scope: also checked on general POMDPs (P(s'|s, a)): the statement does not name the transition matrix.
#include "process.hpp"

namespace apx::proofs {
namespace {
const RegisterRationalClaim kP3c(RationalClaim{
    "P3.c", "the open-loop probability of o_i given the past is a ratio of open-loop probabilities",
    "P(o_i | a_{0:i}, o_{0:i-1}) = P(o_{0:i} | a_{0:i}) / P(o_{0:i-1} | a_{0:i-1})",
    "left: the state filter from sums over state paths; right: ratio of sums over state paths", false,
    [](const CheckCase& c, const std::function<bool(Comparison&&)>& emit) {
      for (int t = 1; t <= c.horizon; ++t)
        for (const Sequence& y : all_sequences(c.model, t))
          for (std::size_t i = 1; i < y.actions.size(); ++i) {
            auto filt = filtered_observation(c, y, i);
            if (!filt) continue;
            nlohmann::json where = sequence_json(c.model, y);
            where["i"] = i;
            Comparison cmp{where, *filt, open_prefix(c, y, i + 1) / open_prefix(c, y, i)};
            if (!emit(std::move(cmp))) return;
          }
    }}, ClaimScope::AlsoGeneral);
}  // namespace
}  // namespace apx::proofs

// P1.example (the proof of Proposition 1): the proof's HMM, two initial states with prior
// [1/2, 1/2]; S1 emits 0 when S0 = 0 and 1 when S0 = 1; S2 then emits some o'. The proof states
//   b_1 = [1,0] or [0,1],  R(b_1) = -H(S0|o) + H(S0|lambda) = 1,  b_2 = b_1,
//   R(b_2) = -H(S0|o' o) + H(S0|o) = 0,
// so one belief would need two rewards. The concrete model is models/prop1.json: its step 0 is
// the uninformative look at S0 (observation "n", so H(S0 | y_{0:0}) = H(S0 | lambda)), its steps
// 1 and 2 are the proof's S1 and S2. Every stated value is checked on every reachable y_{0:2}:
// beliefs exactly (as rationals), rewards in bits with MPFI. Only the prop1.json case applies.
#include "expectations.hpp"

namespace apx::proofs {
namespace {
// P(S0 = s | y) over S_0, from path sums.
std::vector<Rational> belief(const CheckCase& c, const Sequence& y) {
  Rational py = joint_by_paths(c.model, c.policy, y);
  std::vector<Rational> b;
  for (int s0 : c.model.initial_support) b.push_back(c.model.initial[s0] * joint_by_paths(c.model, c.policy, y, s0) / py);
  return b;
}
Mpfi entropy_bits(const std::vector<Rational>& b) {
  Mpfi h = 0;
  for (const auto& x : b)
    if (x != 0) h -= mpfi_of(x) * log_enclosure(x, kClaimPrecisionBits);
  return Mpfi(h / log(Mpfi(2)));
}

const RegisterIntervalClaim kP1example(IntervalClaim{
    "P1.example", "the proof's HMM: b_1 = [1,0] or [0,1], R(b_1) = 1, b_2 = b_1, R(b_2) = 0",
    "b_1 in {[1,0],[0,1]}; R(b_1) = -H(S0|o) + H(S0|lambda) = 1; b_2 = b_1; R(b_2) = -H(S0|o' o) + H(S0|o) = 0",
    "beliefs as exact posteriors from path sums; rewards as differences of MPFI entropies (bits)",
    [](const CheckCase& c, const std::function<bool(IntervalComparison&&)>& emit) {
      if (c.label != "prop1.json" || c.horizon != 2) return;
      const MpfiPrecision precision(kClaimPrecisionBits);
      for (const Sequence& y : all_sequences(c.model, 2)) {
        if (joint_by_paths(c.model, c.policy, y) == 0) continue;
        auto b0 = belief(c, prefix(y, 1)), b1 = belief(c, prefix(y, 2)), b2 = belief(c, y);
        const std::string o1 = c.model.observations[y.observations[1]];
        std::vector<Rational> stated = o1 == "0" ? std::vector<Rational>{1, 0} : std::vector<Rational>{0, 1};
        nlohmann::json where = sequence_json(c.model, y);
        for (std::size_t k = 0; k < b1.size(); ++k) {
          where["value"] = "b_1[" + std::to_string(k) + "]";
          if (!emit(IntervalComparison{where, mpfi_of(b1[k]), mpfi_of(stated[k])})) return;
          where["value"] = "b_2[" + std::to_string(k) + "] = b_1[" + std::to_string(k) + "]";
          if (!emit(IntervalComparison{where, mpfi_of(b2[k]), mpfi_of(b1[k])})) return;
        }
        where["value"] = "R(b_1) = -H(S0|y_{0:1}) + H(S0|y_{0:0})";
        if (!emit(IntervalComparison{where, Mpfi(entropy_bits(b0) - entropy_bits(b1)), Mpfi(1)})) return;
        where["value"] = "R(b_2) = -H(S0|y_{0:2}) + H(S0|y_{0:1})";
        if (!emit(IntervalComparison{where, Mpfi(entropy_bits(b1) - entropy_bits(b2)), Mpfi(0)})) return;
      }
    }});
}  // namespace
}  // namespace apx::proofs

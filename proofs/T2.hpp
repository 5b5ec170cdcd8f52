// Theorem 2's Lipschitz check (T2.cpp), with the bounds as parameters so that its logic can be
// tested on a bound that is too tight.
#pragma once
#include <functional>

#include "expectations.hpp"

namespace apx::proofs {

// A bound from log |S0| and T + 1, as a certified enclosure.
using LipschitzBound = std::function<Mpfi(const Mpfi& log_states, const Mpfi& horizon_plus_one)>;

// ||grad H||_2 <= bound0 and ||grad^2 H||_F <= bound1 at random logits (magnitudes 1 and 10) on the
// cases: HOLDS when every certified norm is below its bound, REFUTED when one certainly exceeds it.
ClaimResult check_lipschitz(const std::vector<CheckCase>& cases, const LipschitzBound& bound0,
                            const LipschitzBound& bound1);

// The constants derived in T2.cpp: L0 = log|S0| (T+1) sqrt 2, L1 = log|S0| ((T+1) + 2 (T+1)^2).
Mpfi lipschitz_l0(const Mpfi& log_states, const Mpfi& horizon_plus_one);
Mpfi lipschitz_l1(const Mpfi& log_states, const Mpfi& horizon_plus_one);

}  // namespace apx::proofs

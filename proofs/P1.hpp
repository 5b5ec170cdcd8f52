// Proposition 1's linear feasibility problem, for the check in P1.cpp and its tests: is there a
// stationary belief-based reward R with sum_{i<=t} R(b_i) = target(b_0..b_t) on every reachable
// history? Solved exactly with CGAL's LP solver (see P1.cpp for the formulation).
#pragma once
#include <functional>

#include "expectations.hpp"

namespace apx::proofs {

// The value to reproduce on a history, from the beliefs b_i = P(S0 | y_{0:i}) along it, as an
// enclosure whose endpoints are exact (MPFR) values.
using BeliefTarget = std::function<Mpfi(const std::vector<std::vector<Rational>>& beliefs)>;

struct BeliefRewardLp {
  Rational eps_star;  // the least worst violation, exact; > 0 certifies that no R exists
  std::size_t beliefs = 0, constraints = 0;
};
BeliefRewardLp belief_reward_lp(const CheckCase& c, const BeliefTarget& target);

// -H(S0 | y_{0:t}) in bits from the last belief: Proposition 1's target.
Mpfi negative_entropy_bits(const std::vector<std::vector<Rational>>& beliefs);

}  // namespace apx::proofs

// Seeded random models and policies with rational entries and zeros: the families that the
// tests, the benchmark and the claim checks run on.
#pragma once
#include <cstdint>

#include "apx/model/model.hpp"
#include "apx/model/policy.hpp"

namespace apx {

struct RandomModelSpec {
  int states = 3, observations = 2, actions = 2;
  double zero_fraction = 0.3;  // chance that an entry is forced to 0 (each row keeps one positive)
  int denominator = 12;        // entries are multiples of 1/denominator before normalisation
  // a general POMDP: one transition matrix per action (the first is the paper-class model's,
  // so a seed's other entries do not change); the paper's class when they all come out equal
  bool action_dependent = false;
};

Model random_model(std::uint64_t seed, const RandomModelSpec& spec);
// logits: rational logits in [-2, 2] with step 1/4; otherwise rational probabilities with zeros.
Policy random_policy(std::uint64_t seed, const Model& m, int memory, bool logits, double zero_fraction = 0.2);

}  // namespace apx

// Hash steps and the random stream, written once. Every hash and seed in apx goes through these,
// so the constants live in one place (SplitMix64's and FNV-1a's).
#pragma once
#include <cstdint>

namespace apx::hash {

constexpr std::uint64_t kGolden = 0x9e3779b97f4a7c15ull;  // 2^64 / golden ratio
constexpr std::uint64_t kFnvPrime = 0x100000001b3ull;

// SplitMix64's output function of state z + golden (Steele, Lea and Flood 2014): a bijection
// of 64-bit words whose outputs pass BigCrush as a counter-based stream.
constexpr std::uint64_t splitmix64(std::uint64_t z) {
  z += kGolden;
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
  return z ^ (z >> 31);
}

// One FNV-1a-style step over a 64-bit word: (h xor v) * prime.
constexpr std::uint64_t fnv_step(std::uint64_t h, std::uint64_t v) { return (h ^ v) * kFnvPrime; }

// One polynomial step: h * 1000003 xor v (the hash tables of rationals and doubles).
constexpr std::uint64_t poly_step(std::uint64_t h, std::uint64_t v) { return h * 1000003u ^ v; }

// The i-th seed derived from a seed: seed * 1000003 + i (the claim catalogue's random cases and
// the estimator checks' batches; their cases depend on exactly this rule).
constexpr std::uint64_t seed_step(std::uint64_t seed, std::uint64_t i) { return seed * 1000003u + i; }

// Combining step with a multiplicative finish (boost's hash_combine shape): order-dependent.
constexpr std::uint64_t combine(std::uint64_t h, std::uint64_t v) {
  h ^= v + kGolden + (h << 6) + (h >> 2);
  return h * 0xff51afd7ed558ccdull;
}

// A coin from a seed: the top bit of a two-round multiply-xorshift mix (the claim catalogue's
// choice of logit or probability policies; its cases depend on exactly these constants).
constexpr bool seed_coin(std::uint64_t s) {
  std::uint64_t h = (s + kGolden) * 0xbf58476d1ce4e5b9ull;
  h = (h ^ (h >> 31)) * 0x94d049bb133111ebull;
  return ((h ^ (h >> 29)) >> 63) != 0;
}

// SplitMix64 as a stream: next() returns splitmix64(state) and advances the state by golden.
struct SplitMix64 {
  std::uint64_t state;
  std::uint64_t next() {
    const std::uint64_t r = splitmix64(state);
    state += kGolden;
    return r;
  }
  double uniform() { return static_cast<double>(next() >> 11) * 0x1.0p-53; }  // [0, 1), 53 bits
};

// The stream of trajectory k under `seed` (the sampled estimator: one counter-based stream per
// trajectory, so results do not depend on the thread count); its first output is skipped.
inline SplitMix64 trajectory_stream(std::uint64_t seed, std::uint64_t k) {
  SplitMix64 s{seed * kGolden ^ (k + 0x632be59bd9b4e019ull)};
  s.next();
  return s;
}

// A chained stream: state <- splitmix64(state), each output's top 53 bits as a uniform in
// [0, 1) (apx train's initial logits; its runs depend on exactly this rule).
struct ChainedSplitMix64 {
  std::uint64_t state;
  double uniform() {
    state = splitmix64(state);
    return static_cast<double>(state >> 11) * 0x1.0p-53;
  }
};

// Iteration i's seed of a run seeded `seed` (apx train's sampled gradients).
constexpr std::uint64_t iteration_seed(std::uint64_t seed, std::uint64_t i) { return splitmix64(seed * kFnvPrime + i); }

// The seed of bounds mode's merge keys (a hash of the memory state and the gridded entries).
constexpr std::uint64_t kMergeKeySeed = 0x12345678;

}  // namespace apx::hash

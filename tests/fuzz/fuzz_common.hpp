// What the libFuzzer harnesses share: inputs as text, the errors a reader may raise (anything
// else escaping is a finding), and a tiny enumeration on every small model that parses, so the
// engine meets odd but valid models (zero rows, one state, unreachable states, huge denominators).
#pragma once
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstdio>
#include <string>

#include "apx/engine/engine.hpp"
#include "apx/common/error.hpp"
#include "apx/model/policy.hpp"
#include "../helpers.hpp"

namespace apx::fuzz {

inline std::string text_of(const std::uint8_t* data, std::size_t size) {
  return std::string(reinterpret_cast<const char*>(data), size);
}

// A harness's invariant failed: abort, so libFuzzer saves the input as a crash.
[[noreturn]] inline void finding(const std::string& what) {
  std::fprintf(stderr, "apx fuzz finding: %s\n", what.c_str());
  std::abort();
}

// Runs `f`; the refusals a reader or the engine may give are expected, every other exception
// propagates (libFuzzer reports it as a crash).
template <class F>
void expecting_refusals(F&& f) {
  try {
    f();
  } catch (const InputError&) {
  } catch (const WorkRefused&) {
  }
}

// The model the policy and trajectory harnesses read for: models/memory2.json (two actions, two
// observations), loaded once.
inline const Model& fixed_model() {
  static const Model m = load_model(APX_SOURCE_DIR "/models/memory2.json");
  return m;
}

inline bool small(const Model& m) { return m.n_states() <= 8 && m.n_obs() <= 4 && m.n_actions() <= 3; }


// H(S0 | Y_{0:T}) for T <= 2 in the arithmetic the policy allows, checked against what holds for
// every model: lower <= upper and 0 <= H <= log2 |S0| (conditioning does not raise entropy).
inline void tiny_enumeration(const Model& m, const Policy& p) {
  for (int T = 0; T <= 2; ++T) {
    EngineOptions o;
    o.horizon = T;
    o.arithmetic = p.has_rational_probabilities() ? Arithmetic::Exact : Arithmetic::Interval;
    o.precision_bits = 64;
    o.mode = T == 2 ? Mode::Merged : Mode::Tree;
    o.gradient = true;
    o.max_work = 2e4;  // a count bounds the run (libFuzzer's -timeout catches a hang)
    EngineResult r = evaluate(m, p, o);
    const double lo = r.entropy.lo, hi = r.entropy.hi;
    const double bound = std::log2(static_cast<double>(m.initial_support.size()));
    if (!(lo <= hi)) finding("an enclosure with lower > upper");
    if (hi < -1e-9 || lo > bound + 1e-9) finding("H(S0|Y) outside [0, log2 |S0|]");
    if (r.gradient.size() != static_cast<std::size_t>(p.n_params())) finding("a gradient of the wrong size");
  }
}

}  // namespace apx::fuzz

// Shared test helpers: where the embedded models live, and reading decimal enclosures exactly.
#pragma once
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "apx/engine/engine.hpp"
#include "apx/model/model.hpp"
#include "apx/model/policy.hpp"

namespace apx::test {

// APX_TEST_SCALE (default 1) scales the random-case loops, as FLINT's test multiplier does: the
// sanitizer tier (tools/sanitize.sh) runs the same tests on a quarter of their cases.
inline double test_scale() {
  static const double scale = [] {
    const char* text = std::getenv("APX_TEST_SCALE");
    const double s = text ? std::atof(text) : 1.0;
    return s > 0 ? s : 1.0;
  }();
  return scale;
}
// n cases at the scale (at least one).
inline int scaled(int n) { return std::max(1, static_cast<int>(std::lround(n * test_scale()))); }
// Every case at scale 1; below, an evenly spread share of them (each kind keeps some).
template <class T>
std::vector<T> scaled(const std::vector<T>& all) {
  const double s = test_scale();
  if (s >= 1) return all;
  std::vector<T> kept;
  for (std::size_t i = 0; i < all.size(); ++i)
    if (std::floor((i + 1) * s) > std::floor(i * s)) kept.push_back(all[i]);
  return kept;
}

// The memory-0 policy of uniform probabilities (exact arithmetic).
inline Policy uniform_probabilities(const Model& m) {
  Policy p = empty_policy(m, 0);
  p.param = Parameterization::Probabilities;
  p.values.assign(static_cast<std::size_t>(p.n_memory()),
                  std::vector<Rational>(static_cast<std::size_t>(m.n_actions()), Rational(1, m.n_actions())));
  return p;
}

inline std::string model_path(const std::string& name) { return std::string(APX_SOURCE_DIR) + "/models/" + name; }

// A file of the project's shared folder beside the repository (../shared/NAME). Tests that need
// one fail with this message when it is missing, not with an unrelated error.
inline std::string shared_path(const std::string& name) {
  const std::string path = std::string(APX_SOURCE_DIR) + "/../shared/" + name;
  if (!std::ifstream(path))
    throw std::runtime_error("this test needs " + path + ": check out the project's shared folder beside the repository");
  return path;
}

// [lower, upper] of an enclosure as exact rationals (the printed decimals are exact values).
inline Rational lower_q(const Enclosure& e) { return *parse_rational(e.lower); }
inline Rational upper_q(const Enclosure& e) { return *parse_rational(e.upper); }
// True when the decimal reference `ref` (exact to +-slack) lies within the enclosure.
inline bool encloses(const Enclosure& e, const Rational& ref, const Rational& slack = Rational(0)) {
  return lower_q(e) - slack <= ref && ref <= upper_q(e) + slack;
}
inline bool overlaps(const Enclosure& a, const Enclosure& b) {
  return lower_q(a) <= upper_q(b) && lower_q(b) <= upper_q(a);
}

inline EngineOptions options(int horizon, Arithmetic ar, Mode mode, int threads = 1, bool hessian = false) {
  EngineOptions o;
  o.horizon = horizon;
  o.arithmetic = ar;
  o.mode = mode;
  o.threads = threads;
  o.hessian = hessian;
  o.precision_bits = ar == Arithmetic::Interval ? 53 : 128;
  return o;
}

// The arithmetics as light tags (no MPFI or CGAL header), for tests typed over them
// (TEMPLATE_TEST_CASE); tests/certified/ types over the arithmetics themselves.
struct ExactRun {
  static constexpr Arithmetic kind = Arithmetic::Exact;
  static constexpr int bits = 128;
};
struct IntervalRun {  // double intervals
  static constexpr Arithmetic kind = Arithmetic::Interval;
  static constexpr int bits = 53;
};
struct MpfiRun {  // MPFI intervals
  static constexpr Arithmetic kind = Arithmetic::Interval;
  static constexpr int bits = 160;
};
struct DoubleRun {
  static constexpr Arithmetic kind = Arithmetic::Double;
  static constexpr int bits = 128;
};
template <class Run>
EngineOptions run_options(int horizon, Mode mode, int threads = 1, bool hessian = false) {
  EngineOptions o = options(horizon, Run::kind, mode, threads, hessian);
  o.precision_bits = Run::bits;
  return o;
}

}  // namespace apx::test

// The result assembly: a run's EngineResult from its strategy's sums, H = -sum P log r (and
// its derivatives) in the chosen base, widened by what pruning left out; the Hessian mirrored
// from its upper triangle. Internal to src/engine/enumeration/.
#pragma once
#include <cmath>
#include <cstddef>
#include <cstdint>

#include "apx/engine/engine.hpp"
#include "apx/numbers/arith.hpp"
#include "enumeration_count.hpp"
#include "operators.hpp"

namespace apx::engine {

// What a strategy reports besides the sums.
struct StrategyOutcome {
  const char* mode = "tree";
  std::uint64_t classes = 0;       // forward states expanded (tree: nodes; merged: distinct classes)
  std::uint64_t exact_checks = 0;  // merged, interval: merges confirmed in exact rationals
  std::uint64_t hull_merges = 0;   // merged, interval, no derivatives: merges by hull
  double pruned_mass = 0;          // merged: upper bound on the probability pruned
  double work = 0;                 // merged: bytes of every level built (EngineResult::work)
};

// H = -sum P log r, gradient and Hessian likewise (each divided by ln 2 for bits), from the
// strategy's sums; pruning's bound widens the enclosures.
template <class A>
EngineResult assemble_result(const Accumulator<A>& acc, const StrategyOutcome& how, const EngineOptions& o, int S, int dim,
                             int bits) {
  using R = typename A::R;
  EngineResult res;
  res.arithmetic = arithmetic_name(A::kind);
  res.log_base = o.log2 ? "2" : "e";
  res.mode = how.mode;
  res.derivatives = o.derivatives == Derivatives::Score ? "score" : "jets";
  res.horizon = o.horizon;
  res.precision_bits = NumberTraits<R>::fixed_bits ? NumberTraits<R>::fixed_bits : o.precision_bits;
  res.working_bits = NumberTraits<R>::fixed_bits ? NumberTraits<R>::fixed_bits : mpfi_working_bits(o.precision_bits);
  res.sequences = count_str(acc.sequences);
  res.classes = how.classes;
  res.exact_merge_checks = how.exact_checks;
  res.hull_merges = how.hull_merges;
  res.pruned_mass = how.pruned_mass;
  res.work = how.work;
  const double pruned = how.pruned_mass;
  using RT = NumberTraits<R>;
  R scale = o.log2 ? R(R(-1) / A::ln2(bits)) : R(-1);
  res.entropy = A::enclose(R(acc.hv * scale));
  // what pruning left out: at most mass * log|S0| (in the chosen base), times T + 1 for derivatives
  const double log_s = std::log(static_cast<double>(S)) / (o.log2 ? std::log(2.0) : 1.0);
  const double drop_h = pruned > 0 ? std::nextafter(pruned * (log_s * (1 + 1e-14)), INFINITY) : 0.0;
  const double drop_g = std::nextafter(drop_h * (o.horizon + 1), INFINITY);
  if (pruned > 0) res.entropy = A::enclose(RT::widened(R(acc.hv * scale), 0.0, drop_h));
  for (std::size_t i = 0; i < acc.hg.size(); ++i)
    res.gradient.push_back(pruned > 0 ? A::enclose(RT::widened(R((acc.hg[i] + A::to_r(acc.pg[i])) * scale), -drop_g, drop_g))
                                      : A::enclose(R((acc.hg[i] + A::to_r(acc.pg[i])) * scale)));
  // the leaves add the upper triangle only (the Hessian is symmetric)
  const std::size_t D = static_cast<std::size_t>(dim);
  res.hessian.resize(acc.hh.size());
  for (std::size_t i = 0; i < D && !acc.hh.empty(); ++i)
    for (std::size_t j = i; j < D; ++j) {
      res.hessian[i * D + j] = A::enclose(R((acc.hh[i * D + j] + A::to_r(acc.ph[i * D + j])) * scale));
      res.hessian[j * D + i] = res.hessian[i * D + j];
    }
  return res;
}

}  // namespace apx::engine

#include "apx/numbers/interval.hpp"

#include <limits>
#include <unordered_map>
#include <utility>

#include "apx/hash.hpp"

namespace apx {

Enclosure enclosure_of(const DInterval& x) { return enclosure_of_bounds(x.inf(), x.sup()); }

DInterval dinterval_of(const Rational& q) {
  mpfr_t t;
  mpfr_init2(t, 53);
  mpfr_set_q(t, q.backend().data(), MPFR_RNDD);
  double lo = mpfr_get_d(t, MPFR_RNDD);
  mpfr_set_q(t, q.backend().data(), MPFR_RNDU);
  double hi = mpfr_get_d(t, MPFR_RNDU);
  mpfr_clear(t);
  return DInterval(lo, hi);
}

DInterval dinterval_of(const Mpfi& x) {
  const mpfi_t& v = x.backend().data();
  return DInterval(mpfr_get_d(&v->left, MPFR_RNDD), mpfr_get_d(&v->right, MPFR_RNDU));
}

namespace {
DInterval log_by_mpfr(const DInterval& x) {
  const double inf = std::numeric_limits<double>::infinity();
  if (x.sup() <= 0) return DInterval(-inf, inf);  // log undefined: say nothing
  mpfr_t t;
  mpfr_init2(t, 53);
  double lo = -inf, hi;
  if (x.inf() > 0 && x.sup() < inf) {  // one logarithm where x is narrow (log_bounds_narrow)
    mpfr_t u;
    mpfr_init2(u, 53);
    mpfr_set_d(t, x.inf(), MPFR_RNDN);  // exact: 53 bits hold a double
    mpfr_set_d(u, x.sup(), MPFR_RNDN);
    log_bounds_narrow(t, u, t, u);
    lo = mpfr_get_d(t, MPFR_RNDD);  // exact at 53 bits
    hi = mpfr_get_d(u, MPFR_RNDU);
    mpfr_clear(u);
    mpfr_clear(t);
    return DInterval(lo, hi);
  }
  if (x.inf() > 0) {
    mpfr_set_d(t, x.inf(), MPFR_RNDN);
    mpfr_log(t, t, MPFR_RNDD);
    lo = mpfr_get_d(t, MPFR_RNDD);
  }
  mpfr_set_d(t, x.sup(), MPFR_RNDN);
  mpfr_log(t, t, MPFR_RNDU);
  hi = mpfr_get_d(t, MPFR_RNDU);
  mpfr_clear(t);
  return DInterval(lo, hi);
}

struct PairHash {
  std::size_t operator()(const std::pair<double, double>& p) const {
    return hash::poly_step(std::hash<double>()(p.first), std::hash<double>()(p.second));
  }
};
constexpr std::size_t kLogCacheEntries = 1 << 16;
}  // namespace

DInterval log_enclosure(const DInterval& x) {
  thread_local std::unordered_map<std::pair<double, double>, DInterval, PairHash> cache;
  if (cache.size() >= kLogCacheEntries) cache.clear();
  auto key = std::make_pair(x.inf(), x.sup());
  auto it = cache.find(key);
  if (it != cache.end()) return it->second;
  DInterval v = log_by_mpfr(x);
  cache.emplace(key, v);
  return v;
}

}  // namespace apx

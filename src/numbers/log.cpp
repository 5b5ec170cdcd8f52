// The certified logarithm: every leaf of a certified run takes a few, and MPFR's own logarithm
// (AGM, about 1.8 us at 92 bits) cost more than the rest of the leaf. Below 257 bits the bounds
// come from a table and a short series instead (the mathematics is in log.hpp): per precision
// here for MPFR; for double intervals bounds mode's table and series (directed.hpp), evaluated
// in interval arithmetic under the one upward rounding mode instead of one pass per direction.
#include "apx/numbers/log.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <memory>
#include <unordered_map>
#include <vector>

#include "apx/hash.hpp"
#include "apx/numbers/directed.hpp"
#include "apx/numbers/interval.hpp"

namespace apx {

namespace {

constexpr int kCells = 256;  // table cells [c_k, c_k + 1/256) of [1, 2), c_k = 1 + k/256

// n with (2^-9)^(2n+1) <= 2^-(p+4): the tail u^(2n+1) below the last bits.
int series_terms(long p) { return std::max<int>(1, static_cast<int>((p - 5 + 17) / 18)); }

// The table cell of m in [1, 2) from a double rounded down (so c <= m, and m - c < 2^-8 + 2^-52).
int cell_of(double m_down) { return std::clamp(static_cast<int>((m_down - 1.0) * kCells), 0, kCells - 1); }
double cell_start(int k) { return 1.0 + static_cast<double>(k) / kCells; }  // exact

// One precision's constants, rounded down ([0]) and up ([1]): log 2, 1/(2j+1), and log c_k
// (computed when first needed: a run touches few cells early and most later).
class SeriesTables {
 public:
  explicit SeriesTables(mpfr_prec_t p) : prec_(p), terms_(series_terms(p)) {
    for (int d = 0; d < 2; ++d) {
      const mpfr_rnd_t r = d ? MPFR_RNDU : MPFR_RNDD;
      mpfr_init2(ln2_[d], p);
      mpfr_const_log2(ln2_[d], r);
      coef_[d].resize(terms_);
      for (int j = 0; j < terms_; ++j) {
        mpfr_init2(&coef_[d][j], p);
        mpfr_set_ui(&coef_[d][j], 1, MPFR_RNDN);
        mpfr_div_ui(&coef_[d][j], &coef_[d][j], static_cast<unsigned long>(2 * j + 1), r);
      }
      table_[d].resize(kCells);
      for (auto& t : table_[d]) mpfr_init2(&t, p);
    }
    for (auto* s : {m_, t_, s_, u_, u2_, q_, tail_}) mpfr_init2(s, p);
    have_.fill(false);
  }
  ~SeriesTables() {
    for (int d = 0; d < 2; ++d) {
      mpfr_clear(ln2_[d]);
      for (auto& c : coef_[d]) mpfr_clear(&c);
      for (auto& t : table_[d]) mpfr_clear(&t);
    }
    for (auto* s : {m_, t_, s_, u_, u2_, q_, tail_}) mpfr_clear(s);
  }
  SeriesTables(const SeriesTables&) = delete;
  SeriesTables& operator=(const SeriesTables&) = delete;

  mpfr_prec_t prec() const { return prec_; }

  // A bound of log x (x > 0 finite, precision prec()): below it when !upper, above it when upper.
  void bound(mpfr_ptr out, mpfr_srcptr x, bool upper) {
    const int d = upper ? 1 : 0;
    const mpfr_rnd_t r = upper ? MPFR_RNDU : MPFR_RNDD, against = upper ? MPFR_RNDD : MPFR_RNDU;
    const long E = static_cast<long>(mpfr_get_exp(x)) - 1;  // x = 2^E m, m in [1, 2)
    mpfr_mul_2si(m_, x, -E, MPFR_RNDN);                      // exact
    const int k = cell_of(mpfr_get_d(m_, MPFR_RNDD));
    const double c = cell_start(k);
    // u = (m - c) / (m + c), rounded in the bound's direction (m - c is exact: a multiple of m's
    // ulp below 2^-7; rounding it anyway costs nothing and needs no argument)
    mpfr_sub_d(t_, m_, c, r);
    mpfr_add_d(s_, m_, c, against);
    mpfr_div(u_, t_, s_, r);
    mpfr_sqr(u2_, u_, r);
    // q = sum_{j<n} u^(2j) / (2j+1) by Horner: nonnegative terms, each step rounded in r
    mpfr_set(q_, &coef_[d][terms_ - 1], r);
    for (int j = terms_ - 2; j >= 0; --j) {
      mpfr_mul(q_, q_, u2_, r);
      mpfr_add(q_, q_, &coef_[d][j], r);
    }
    mpfr_mul(q_, q_, u_, r);
    mpfr_mul_2ui(q_, q_, 1, r);  // 2 u q: the series' first n terms
    if (upper) {                  // the tail, below u^(2n+1) (log.hpp)
      mpfr_pow_ui(tail_, u2_, static_cast<unsigned long>(terms_), MPFR_RNDU);
      mpfr_mul(tail_, tail_, u_, MPFR_RNDU);
      mpfr_add(q_, q_, tail_, MPFR_RNDU);
    }
    mpfr_add(q_, q_, table(k, d), r);
    // E log 2: the bound of log 2 that moves E log 2 in r's direction
    mpfr_mul_si(tail_, ln2_[(E >= 0) == upper ? 1 : 0], E, r);
    mpfr_add(out, q_, tail_, r);
  }

 private:
  mpfr_srcptr table(int k, int d) {
    if (!have_[k]) {
      mpfr_t c;
      mpfr_init2(c, 16);
      mpfr_set_d(c, cell_start(k), MPFR_RNDN);  // exact: 9 bits
      mpfr_log(&table_[0][k], c, MPFR_RNDD);
      mpfr_log(&table_[1][k], c, MPFR_RNDU);
      mpfr_clear(c);
      have_[k] = true;
    }
    return &table_[d][k];
  }

  mpfr_prec_t prec_;
  int terms_;
  mpfr_t ln2_[2];
  std::vector<__mpfr_struct> coef_[2], table_[2];
  std::array<bool, kCells> have_;
  mpfr_t m_, t_, s_, u_, u2_, q_, tail_;
};

// This thread's tables at precision p (a few precisions kept: exact runs' logarithms and an MPFI
// run's may alternate on one thread).
SeriesTables& tables_at(mpfr_prec_t p) {
  thread_local std::vector<std::unique_ptr<SeriesTables>> kept;
  for (auto& t : kept)
    if (t->prec() == p) return *t;
  if (kept.size() >= 4) kept.erase(kept.begin());
  kept.push_back(std::make_unique<SeriesTables>(p));
  return *kept.back();
}

}  // namespace

void log_bound(mpfr_ptr out, mpfr_srcptr x, bool upper) {
  const mpfr_prec_t p = mpfr_get_prec(out);
  if (p > kLogSeriesMaxBits || mpfr_get_prec(x) > p) {
    mpfr_log(out, x, upper ? MPFR_RNDU : MPFR_RNDD);
    return;
  }
  tables_at(p).bound(out, x, upper);
}

void log_into(Mpfi& out, const Mpfi& x) {
  mpfi_srcptr xv = x.backend().data();
  mpfi_ptr rv = out.backend().data();
  if (mpfi_get_prec(rv) != mpfi_get_prec(xv)) mpfi_set_prec(rv, mpfi_get_prec(xv));
  mpfr_srcptr lo = &xv->left, hi = &xv->right;
  if (!mpfr_regular_p(lo) || !mpfr_number_p(hi) || mpfr_sgn(lo) <= 0) {
    mpfi_log(rv, xv);  // unbounded below (or undefined): MPFI's answer
    return;
  }
  log_bound(&rv->left, lo, false);
  log_bound(&rv->right, hi, true);
}

Mpfi log_enclosure(const Mpfi& x) {
  Mpfi r;
  log_into(r, x);
  return r;
}

namespace {
struct RationalHash {
  std::size_t operator()(const Rational& q) const { return rational_hash(q); }
};
constexpr std::size_t kLogCacheEntries = 1 << 16;
}  // namespace

Mpfi log_enclosure(const Rational& q, int bits) {
  thread_local std::unordered_map<Rational, Mpfi, RationalHash> cache;
  thread_local int cached_bits = 0;
  const int working = mpfi_working_bits(bits);
  if (cached_bits != working || cache.size() >= kLogCacheEntries) {
    cache.clear();
    cached_bits = working;
  }
  auto it = cache.find(q);
  if (it != cache.end()) return it->second;
  Mpfi x;
  mpfi_set_prec(x.backend().data(), static_cast<mpfr_prec_t>(working));
  mpfi_set_q(x.backend().data(), q.backend().data());
  Mpfi v = log_enclosure(x);
  cache.emplace(q, v);
  return v;
}

// ---- double intervals: directed.hpp's table and three-term series, in CGAL's interval arithmetic ----

namespace {

// log [lo, hi] for 0 < lo <= hi < inf, under upward rounding; E and the cell from lo.
DInterval log_positive(double lo, double hi) {
  const LogTable& T = log_table();
  // 1/(2j+1) for the series' three terms (directed.hpp), first enclosed under upward rounding
  static const std::array<DInterval, 3> coef = {DInterval(1), DInterval(1) / 3, DInterval(1) / 5};
  int e = 0;
  (void)std::frexp(lo, &e);  // lo = f 2^e, f in [1/2, 1): subnormals included
  const int E = e - 1;
  const double mlo = std::ldexp(lo, -E), mhi = std::ldexp(hi, -E);  // exact (mhi may overflow: then wide)
  const int k = cell_of(mlo);
  const double c = cell_start(k);
  // u increases with m: its bounds from each end (an interval m would widen u by u (hi - lo) / lo)
  const DInterval u((DInterval(mlo - c) / (mlo + c)).inf(), (DInterval(mhi - c) / (mhi + c)).sup());
  if (!(u.sup() <= 0x1p-8)) {  // lo and hi far apart (or mhi infinite): one bound at each end
    if (lo == hi) return DInterval(-std::numeric_limits<double>::infinity(), std::numeric_limits<double>::infinity());
    return DInterval(log_positive(lo, lo).inf(), log_positive(hi, hi).sup());
  }
  const DInterval u2 = CGAL::square(u);
  const int n = static_cast<int>(coef.size());
  DInterval q = coef[n - 1];
  for (int j = n - 2; j >= 0; --j) q = q * u2 + coef[j];
  DInterval u_pow = u;  // u^(2n+1), for the tail
  for (int j = 0; j < n; ++j) u_pow *= u2;
  const double tail = u_pow.sup();
  const DInterval tail_range = u.inf() >= 0 ? DInterval(0, tail) : DInterval(-tail, tail);
  return 2.0 * u * q + tail_range + DInterval(T.lo[k], T.hi[k]) + static_cast<double>(E) * DInterval(T.ln2_lo, T.ln2_hi);
}

}  // namespace

DInterval log_enclosure(const DInterval& x) {
  if (CGAL::FPU_get_cw() != CGAL_FE_UPWARD) {  // a caller outside the engine's threads
    const DInterval::Protector upward;
    return log_enclosure(x);
  }
  const double inf = std::numeric_limits<double>::infinity();
  if (!(x.sup() > 0)) return DInterval(-inf, inf);  // log undefined: say nothing
  const double lo = x.inf() > 0 ? x.inf() : 0, hi = x.sup();
  if (lo == 0) return DInterval(-inf, hi == inf ? inf : log_positive(hi, hi).sup());
  if (hi == inf) return DInterval(log_positive(lo, lo).inf(), inf);
  return log_positive(lo, hi);
}

}  // namespace apx

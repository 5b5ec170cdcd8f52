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
#include <map>
#include <memory>
#include <mutex>
#include <unordered_map>
#include <vector>

#include "apx/common/hash.hpp"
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

// mpfr_t with a destructor (the tables' entries).
struct Fr {
  mpfr_t v;
  Fr() { mpfr_init2(v, MPFR_PREC_MIN); }
  ~Fr() { mpfr_clear(v); }
  Fr(const Fr&) = delete;
  Fr& operator=(const Fr&) = delete;
};

// One precision's constants, rounded down ([0]) and up ([1]): log 2, 1/(2j+1), log c_k; and
// c_k itself (exact). Built once per process and precision (about 1.3 ms at 98 bits), then
// shared read-only by every thread.
struct SeriesTables {
  mpfr_prec_t prec;
  int terms;
  Fr ln2[2];
  std::vector<Fr> coef[2];
  Fr log_cell[2][kCells], cell[kCells];

  explicit SeriesTables(mpfr_prec_t p) : prec(p), terms(series_terms(p)) {
    for (int d = 0; d < 2; ++d) {
      const mpfr_rnd_t r = d ? MPFR_RNDU : MPFR_RNDD;
      mpfr_set_prec(ln2[d].v, p);
      mpfr_const_log2(ln2[d].v, r);
      coef[d] = std::vector<Fr>(static_cast<std::size_t>(terms));
      for (int j = 0; j < terms; ++j) {
        mpfr_set_prec(coef[d][j].v, p);
        mpfr_set_ui(coef[d][j].v, 1, MPFR_RNDN);
        mpfr_div_ui(coef[d][j].v, coef[d][j].v, static_cast<unsigned long>(2 * j + 1), r);
      }
    }
    for (int k = 0; k < kCells; ++k) {
      mpfr_set_prec(cell[k].v, p);
      mpfr_set_d(cell[k].v, cell_start(k), MPFR_RNDN);  // exact: 9 bits
      for (int d = 0; d < 2; ++d) {
        mpfr_set_prec(log_cell[d][k].v, p);
        mpfr_log(log_cell[d][k].v, cell[k].v, d ? MPFR_RNDU : MPFR_RNDD);
      }
    }
  }
};

const SeriesTables& tables_at(mpfr_prec_t p) {
  // this thread's last lookups first (a run uses one or two precisions), then the shared map
  thread_local std::vector<const SeriesTables*> seen;
  for (const SeriesTables* t : seen)
    if (t->prec == p) return *t;
  static std::mutex mutex;
  static std::map<mpfr_prec_t, std::unique_ptr<const SeriesTables>> built;
  const std::lock_guard<std::mutex> lock(mutex);
  auto& slot = built[p];
  if (!slot) slot = std::make_unique<const SeriesTables>(p);
  if (seen.size() >= 4) seen.erase(seen.begin());
  seen.push_back(slot.get());
  return *slot;
}

// A bound of log x (x > 0 finite, precision p = tables' and out's): below it when !upper, above
// it when upper. Scratch per thread.
void series_bound(mpfr_ptr out, mpfr_srcptr x, bool upper, const SeriesTables& T) {
  struct Scratch {
    mpfr_t m, t, s, u, u2, q, e;
    mpfr_prec_t prec = 0;
    Scratch() { mpfr_inits2(MPFR_PREC_MIN, m, t, s, u, u2, q, e, static_cast<mpfr_ptr>(nullptr)); }
    ~Scratch() { mpfr_clears(m, t, s, u, u2, q, e, static_cast<mpfr_ptr>(nullptr)); }
  };
  thread_local Scratch w;
  if (w.prec != T.prec) {
    for (auto* v : {w.m, w.t, w.s, w.u, w.u2, w.q, w.e}) mpfr_set_prec(v, T.prec);
    w.prec = T.prec;
  }
  const int d = upper ? 1 : 0, n = T.terms;
  const mpfr_rnd_t r = upper ? MPFR_RNDU : MPFR_RNDD, against = upper ? MPFR_RNDD : MPFR_RNDU;
  const long E = static_cast<long>(mpfr_get_exp(x)) - 1;  // x = 2^E m, m in [1, 2)
  mpfr_mul_2si(w.m, x, -E, MPFR_RNDN);                     // exact
  const int k = cell_of(mpfr_get_d(w.m, MPFR_RNDD));
  // u = (m - c) / (m + c), rounded in the bound's direction (m - c is exact: a multiple of m's
  // ulp below 2^-7; rounding it anyway costs nothing and needs no argument)
  mpfr_sub(w.t, w.m, T.cell[k].v, r);
  mpfr_add(w.s, w.m, T.cell[k].v, against);
  mpfr_div(w.u, w.t, w.s, r);
  mpfr_sqr(w.u2, w.u, r);
  // q = sum_{j<n} u^(2j) / (2j+1) by Horner: nonnegative terms, each step rounded in r
  mpfr_set(w.q, T.coef[d][n - 1].v, r);
  for (int j = n - 2; j >= 0; --j) {
    mpfr_mul(w.q, w.q, w.u2, r);
    mpfr_add(w.q, w.q, T.coef[d][j].v, r);
  }
  mpfr_mul(w.q, w.q, w.u, r);
  mpfr_mul_2ui(w.q, w.q, 1, r);  // 2 u q: the series' first n terms
  if (upper) {
    // the tail, below u^(2n+1) (log.hpp), bounded in doubles: u rounded up, 2n+1 products of
    // relative error 2^-53 each (2n+1 < 2^6), so a factor 1 + 2^-40 covers them; below the
    // doubles' normal range (computed below 2^-1000) it is below 2^-999, far below an ulp of the result
    const double ud = mpfr_get_d(w.u, MPFR_RNDU);
    if (ud > 0) {  // u = 0: m = c, the series is exactly 0
      double tail = ud;
      for (int j = 0; j < n; ++j) tail *= ud * ud;
      tail = tail < 0x1p-1000 ? 0x1p-999 : tail * (1 + 0x1p-40);
      mpfr_add_d(w.q, w.q, tail, MPFR_RNDU);
    }
  }
  mpfr_add(w.q, w.q, T.log_cell[d][k].v, r);
  // E log 2: the bound of log 2 that moves E log 2 in r's direction
  mpfr_mul_si(w.e, T.ln2[(E >= 0) == upper ? 1 : 0].v, E, r);
  mpfr_add(out, w.q, w.e, r);
}

}  // namespace

void log_bound(mpfr_ptr out, mpfr_srcptr x, bool upper) {
  const mpfr_prec_t p = mpfr_get_prec(out);
  if (p > kLogSeriesMaxBits || mpfr_get_prec(x) > p) {
    mpfr_log(out, x, upper ? MPFR_RNDU : MPFR_RNDD);
    return;
  }
  series_bound(out, x, upper, tables_at(p));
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

// The enumeration engine, written once and instantiated for each arithmetic at the bottom.
#include "apx/engine.hpp"
#include "apx/hash.hpp"
#include "apx/bounds.hpp"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <chrono>
#include <map>
#include <mutex>
#include <sstream>
#include <thread>
#include <unordered_map>

#include "apx/error.hpp"
#include "apx/number.hpp"
#include "apx/projection.hpp"
#include "apx/uncertain.hpp"

namespace apx {


namespace {

using Count = unsigned __int128;
std::string count_str(Count c) {
  if (c == 0) return "0";
  std::string s;
  while (c > 0) {
    s += static_cast<char>('0' + static_cast<int>(c % 10));
    c /= 10;
  }
  return std::string(s.rbegin(), s.rend());
}

// ---- forward numbers: exact rationals for certified runs, doubles for the uncertified one ----
template <class F> struct ForwardTraits;
template <> struct ForwardTraits<Rational> {
  static Rational from_q(const Rational& q) { return q; }
  static bool is_zero(const Rational& x) { return ExactArith::is_zero(x); }
  template <class A> static typename A::P to_p(const Rational& x) { return A::from_q(x); }
  static std::size_t hash(const Rational& x) {
    const auto* q = x.backend().data();
    std::size_t h = hash::poly_step(std::hash<long>()(mpz_get_si(mpq_numref(q))), std::hash<long>()(mpz_get_si(mpq_denref(q))));
    h ^= mpz_size(mpq_numref(q)) * 7919u + mpz_size(mpq_denref(q));
    return h;
  }
  static bool same_key(const Rational& a, const Rational& b) { return a == b; }
};
template <> struct ForwardTraits<double> {
  static double from_q(const Rational& q) { return q.convert_to<double>(); }
  static bool is_zero(double x) { return x == 0; }
  template <class A> static typename A::P to_p(double x) { return x; }
  // Uncertified merging: histories whose normalised vectors agree on a 2^-36 grid merge, and
  // only with the same zero pattern (a tiny entry is not zero: its children differ, and so
  // would the sequence count).
  static double key(double x) { return x == 0 ? -1.0 : std::nearbyint(std::ldexp(x, 36)); }
  static std::size_t hash(double x) { return std::hash<double>()(key(x)); }
  static bool same_key(double a, double b) { return key(a) == key(b); }
};

// Intervals as forward numbers (interval arithmetic): zero means certainly zero, which is
// exactly the structural zero pattern (model zeros are [0,0] and stay so).
template <> struct ForwardTraits<DInterval> {
  static DInterval from_q(const Rational& q) { return IntervalArith::from_q(q); }
  static bool is_zero(const DInterval& x) { return IntervalArith::is_zero(x); }
  template <class A> static typename A::P to_p(const DInterval& x) { return x; }
  static bool overlap(const DInterval& a, const DInterval& b) { return !(a.sup() < b.inf() || b.sup() < a.inf()); }
  static void hull_into(DInterval& a, const DInterval& b) { a = DInterval(std::min(a.inf(), b.inf()), std::max(a.sup(), b.sup())); }
  static DInterval midpoint(const DInterval& a) { return DInterval(0.5 * a.inf() + 0.5 * a.sup()); }
};
template <> struct ForwardTraits<Mpfi> {
  static Mpfi from_q(const Rational& q) { return mpfi_of(q); }
  static bool is_zero(const Mpfi& x) { return MpfiArith::is_zero(x); }
  template <class A> static typename A::P to_p(const Mpfi& x) { return x; }
  static bool overlap(const Mpfi& a, const Mpfi& b) {
    return mpfr_cmp(&a.backend().data()->right, &b.backend().data()->left) >= 0 &&
           mpfr_cmp(&b.backend().data()->right, &a.backend().data()->left) >= 0;
  }
  static void hull_into(Mpfi& a, const Mpfi& b) { mpfi_union(a.backend().data(), a.backend().data(), b.backend().data()); }
  static Mpfi midpoint(const Mpfi& a) {
    Mpfi r = a;
    mpfi_mid(&r.backend().data()->left, a.backend().data());
    mpfr_set(&r.backend().data()->right, &r.backend().data()->left, MPFR_RNDN);
    return r;
  }
};

// Integers modulo the prime 2^61 - 1: a fingerprint of an exact rational vector that equal
// vectors always share, so the interval filter below never misses a merge.
struct Zp {
  static constexpr std::uint64_t kP = (1ull << 61) - 1;
  std::uint64_t v = 0;
  static std::uint64_t reduce(unsigned __int128 x) {
    std::uint64_t r = static_cast<std::uint64_t>(x & kP) + static_cast<std::uint64_t>(x >> 61);
    return r >= kP ? r - kP : r;
  }
  Zp& operator+=(const Zp& o) {
    v += o.v;
    if (v >= kP) v -= kP;
    return *this;
  }
  Zp operator*(const Zp& o) const { return Zp{reduce(static_cast<unsigned __int128>(v) * o.v)}; }
  Zp& operator*=(const Zp& o) { return *this = *this * o; }
  Zp inverse() const {  // Fermat: v^(p-2); v != 0
    Zp r{1}, b = *this;
    for (std::uint64_t e = kP - 2; e; e >>= 1, b = b * b)
      if (e & 1) r = r * b;
    return r;
  }
  bool operator==(const Zp& o) const { return v == o.v; }
  bool operator!=(const Zp& o) const { return v != o.v; }
  // nullopt when the denominator is divisible by p (then no fingerprint exists).
  static std::optional<Zp> of(const Rational& q) {
    const auto* r = q.backend().data();
    std::uint64_t num = mpz_fdiv_ui(mpq_numref(r), kP), den = mpz_fdiv_ui(mpq_denref(r), kP);
    if (den == 0) return std::nullopt;
    return Zp{num} * Zp{den}.inverse();
  }
};
template <> struct ForwardTraits<Zp> {
  static Zp from_q(const Rational& q) { return Zp::of(q).value_or(Zp{0}); }
  static bool is_zero(const Zp& x) { return x.v == 0; }
};

// acc += a * b without a heap temporary for rationals (the hot loops' main cost was malloc).
template <class P>
inline void fma_into(P& acc, const P& a, const P& b) {
  acc += a * b;
}
inline void fma_into(Rational& acc, const Rational& a, const Rational& b) {
  thread_local Rational tmp;
  if (mpq_sgn(a.backend().data()) == 0 || mpq_sgn(b.backend().data()) == 0) return;
  mpq_mul(tmp.backend().data(), a.backend().data(), b.backend().data());
  mpq_add(acc.backend().data(), acc.backend().data(), tmp.backend().data());
}

// ---- upper bounds of a (nonnegative) mass as a double, for certified pruning ----
inline double upper_of(const DInterval& x) { return x.sup(); }
inline double upper_of(const Mpfi& x) { return mpfr_get_d(&x.backend().data()->right, MPFR_RNDU); }
inline double upper_of(double x) { return x; }
inline double upper_of(const Rational& x) { return std::nextafter(x.convert_to<double>(), INFINITY); }
// x widened by [lo, hi] (lo <= 0 <= hi): the bound of what pruning left out.
inline DInterval widened(const DInterval& x, double lo, double hi) { return x + DInterval(lo, hi); }
inline Mpfi widened(const Mpfi& x, double lo, double hi) {
  Mpfi r = x;
  mpfr_add_d(&r.backend().data()->left, &x.backend().data()->left, lo, MPFR_RNDD);
  mpfr_add_d(&r.backend().data()->right, &x.backend().data()->right, hi, MPFR_RNDU);
  return r;
}
inline double widened(double x, double, double) { return x; }

// ---- approximate heap bytes of a number, for the memory guard ----
inline std::size_t bytes_of(const Rational& q) {
  const auto* r = q.backend().data();
  return sizeof(Rational) + 8 * (mpz_size(mpq_numref(r)) + mpz_size(mpq_denref(r)) + 2);
}
inline std::size_t bytes_of(const Mpfi& x) { return sizeof(Mpfi) + 2 * 8 * ((mpfi_get_prec(x.backend().data()) + 63) / 64); }
inline std::size_t bytes_of(const DInterval&) { return sizeof(DInterval); }
inline std::size_t bytes_of(double) { return sizeof(double); }

// ---- jets: a value with its gradient and Hessian in the softmax logits ----
// A history touches the logits of the memory states it visits only, so its derivatives are
// stored compactly over `sup`, the sorted list of parameters that may be nonzero:
// g[i] = d/dtheta_{sup[i]}, h[i*n+j] = d2/dtheta_{sup[i]} dtheta_{sup[j]}, n = sup.size().
template <class P>
struct Jet {
  P v;
  std::vector<int> sup;
  std::vector<P> g, h;  // h stays empty unless the Hessian is wanted
};

template <class P>
void jet_scale(Jet<P>& u, const P& s) {
  u.v *= s;
  for (auto& x : u.g) x *= s;
  for (auto& x : u.h) x *= s;
}

// Re-lays u over a superset of its support, with zeros at the new parameters.
template <class P>
void jet_extend(Jet<P>& u, const std::vector<int>& sup, bool hess) {
  const std::size_t n = u.sup.size(), m = sup.size();
  std::vector<std::size_t> pos(n);
  for (std::size_t i = 0, k = 0; i < n; ++i) {
    while (sup[k] != u.sup[i]) ++k;
    pos[i] = k;
  }
  // Spare buffers keep their numbers' limbs between calls: zeroing reuses them.
  thread_local std::vector<P> g, h;
  g.resize(m);
  for (auto& x : g) x = 0;
  h.resize(hess ? m * m : 0);
  for (auto& x : h) x = 0;
  for (std::size_t i = 0; i < n; ++i) {
    std::swap(g[pos[i]], u.g[i]);
    if (hess)
      for (std::size_t j = 0; j < n; ++j) std::swap(h[pos[i] * m + pos[j]], u.h[i * n + j]);
  }
  u.sup = sup;
  u.g.swap(g);
  u.h.swap(h);
}

// u += s * w (s a scalar), over the union of the supports.
template <class P>
void jet_axpy(Jet<P>& u, const Jet<P>& w, const P& s, bool hess) {
  fma_into(u.v, w.v, s);
  if (w.sup != u.sup) {
    std::vector<int> uni;
    std::set_union(u.sup.begin(), u.sup.end(), w.sup.begin(), w.sup.end(), std::back_inserter(uni));
    if (uni != u.sup) jet_extend(u, uni, hess);
  }
  const std::size_t n = w.sup.size(), m = u.sup.size();
  std::vector<std::size_t> pos(n);
  for (std::size_t i = 0, k = 0; i < n; ++i) {
    while (u.sup[k] != w.sup[i]) ++k;
    pos[i] = k;
  }
  for (std::size_t i = 0; i < n; ++i) {
    fma_into(u.g[pos[i]], w.g[i], s);
    if (hess)
      for (std::size_t j = 0; j < n; ++j) fma_into(u.h[pos[i] * m + pos[j]], w.h[i * n + j], s);
  }
}


// pi(b | q) as a function of row q's logits: value, d/dtheta_{q,a}, d2/dtheta_{q,a} dtheta_{q,c}.
template <class P>
struct Factor {
  P v;
  std::vector<P> g;  // nA
  std::vector<P> h;  // nA * nA
};

template <class A>
struct Accumulator {
  using P = typename A::P;
  using R = typename A::R;
  // sum_{y,s0} P(s0,y) log r(s0|y) and its derivatives, split into the parts multiplied by
  // the enclosed logarithm (R) and the parts free of it (P: exact in exact arithmetic).
  R hv{0};
  std::vector<R> hg, hh;
  std::vector<P> pg, ph;
  Count sequences = 0;
  void init(int D, bool grad, bool hess) {
    if (grad) {
      hg.assign(D, R(0));
      pg.assign(D, P(0));
    }
    if (hess) {
      hh.assign(static_cast<std::size_t>(D) * D, R(0));
      ph.assign(static_cast<std::size_t>(D) * D, P(0));
    }
  }
  void add(const Accumulator& o) {
    hv += o.hv;
    for (std::size_t i = 0; i < hg.size(); ++i) hg[i] += o.hg[i], pg[i] += o.pg[i];
    for (std::size_t i = 0; i < hh.size(); ++i) hh[i] += o.hh[i], ph[i] += o.ph[i];
    sequences += o.sequences;
  }
};


// acc += p * r without a temporary (an MPFI temporary costs an allocation per term).
template <class A>
inline void add_mul_pr(typename A::R& acc, const typename A::P& p, const typename A::R& r) {
  if constexpr (std::is_same_v<A, ExactArith>) {
    thread_local Mpfi tmp;
    mpfi_ptr t = tmp.backend().data();
    mpfi_srcptr a = acc.backend().data();
    if (mpfi_get_prec(t) != mpfi_get_prec(a)) mpfi_set_prec(t, mpfi_get_prec(a));
    mpfi_mul_q(t, r.backend().data(), p.backend().data());
    mpfi_add(acc.backend().data(), a, t);
  } else {
    acc += p * r;
  }
}

// The model's observable operators in one number type T: column j of A_{o|a} as
// (i, P(i|j) E(o|j,a)) for the nonzero entries, and the emission rows E(o|j,a).
template <class T>
struct Operators {
  using TT = ForwardTraits<T>;
  int N = 0, S = 0, nO = 0;
  std::vector<std::vector<std::vector<std::pair<int, T>>>> op;  // [a*nO+o][j]
  std::vector<std::vector<T>> emit;                              // [a*nO+o][j]
  std::vector<T> initial;                                        // [k*N+s]: mu0(s) at s = S0_k

  explicit Operators(const Model& m) : N(m.n_states()), S(static_cast<int>(m.initial_support.size())), nO(m.n_obs()) {
    const int nA = m.n_actions();
    op.assign(static_cast<std::size_t>(nA) * nO, std::vector<std::vector<std::pair<int, T>>>(N));
    emit.assign(static_cast<std::size_t>(nA) * nO, std::vector<T>(N, TT::from_q(Rational(0))));
    for (int a = 0; a < nA; ++a)
      for (int o = 0; o < nO; ++o)
        for (int j = 0; j < N; ++j) {
          const Rational& e = m.emission[j][a][o];
          emit[a * nO + o][j] = TT::from_q(e);
          if (e == 0) continue;
          for (int i = 0; i < N; ++i)
            if (m.transition[j][i] != 0) op[a * nO + o][j].emplace_back(i, TT::from_q(Rational(e * m.transition[j][i])));
        }
    initial.assign(static_cast<std::size_t>(S) * N, TT::from_q(Rational(0)));
    for (int k = 0; k < S; ++k) initial[k * N + m.initial_support[k]] = TT::from_q(m.initial[m.initial_support[k]]);
  }

  // alpha' = A_{o|a} alpha for each s0 block; returns false when it is all zero.
  bool step(const std::vector<T>& alpha, int a, int o, std::vector<T>& out) const {
    out.assign(alpha.size(), TT::from_q(Rational(0)));
    bool any = false;
    const auto& cols = op[a * nO + o];
    for (int k = 0; k < S; ++k)
      for (int j = 0; j < N; ++j) {
        const T& x = alpha[k * N + j];
        if (TT::is_zero(x)) continue;
        for (const auto& [i, c] : cols[j]) {
          out[k * N + i] += c * x;
          any = true;
        }
      }
    return any;
  }

  // f_k = P(s0_k, o_{0:T} | a_{0:T}) up to the history's scale: the last emission, no transition.
  bool leaf_vector(const std::vector<T>& alpha, int a, int o, std::vector<T>& f) const {
    f.assign(S, TT::from_q(Rational(0)));
    bool any = false;
    const auto& e = emit[a * nO + o];
    for (int k = 0; k < S; ++k)
      for (int j = 0; j < N; ++j) {
        const T& x = alpha[k * N + j];
        if (TT::is_zero(x) || TT::is_zero(e[j])) continue;
        f[k] += e[j] * x;
        any = true;
      }
    return any;
  }
};

struct MergeStats {
  std::uint64_t filtered = 0;      // candidate merges the intervals ruled out
  std::uint64_t exact_checks = 0;  // candidate merges decided by exact rationals
  std::uint64_t hull_merges = 0;   // merges by fingerprint, the class vector widened to the hull
};

template <class A, class F>
class Engine {
 public:
  using P = typename A::P;
  using R = typename A::R;
  using FT = ForwardTraits<F>;
  using JetP = Jet<P>;

  // tree_nodes: the exact node count of a tree run (from estimate_work), for the time guard.
  Engine(const Model& m, const Policy& p, const EngineOptions& o, double tree_nodes)
      : m_(m), p_(p), o_(o), ops_(m), tree_nodes_(tree_nodes) {
    N_ = m.n_states();
    nA_ = m.n_actions();
    nO_ = m.n_obs();
    S_ = static_cast<int>(m.initial_support.size());
    D_ = p.n_params();
    grad_ = o.gradient || o.hessian;
    hess_ = o.hessian;
    // Without derivatives every weight is a nonnegative mass, so a class may hold the hull of
    // the vectors it merges: sum_h m_h f(alpha_h) lies in (sum_h m_h) f(hull) for any f
    // evaluated in interval arithmetic. Merging then needs no exact test (the fingerprint
    // only chooses what to merge). Derivative jets have mixed signs: those runs test exactly.
    hull_merge_ = kFiltered && !grad_;
    build_operators();
    build_factors();
  }

  EngineResult run() {
    auto t0 = std::chrono::steady_clock::now();
    Accumulator<A> acc;
    acc.init(D_, grad_, hess_);
    if (o_.mode == Mode::Tree)
      run_tree(acc);
    else
      run_merged(acc);
    EngineResult res;
    res.arithmetic = arithmetic_name(A::kind);
    res.log_base = o_.log2 ? "2" : "e";
    res.mode = o_.mode == Mode::Tree ? "tree" : "merged";
    res.horizon = o_.horizon;
    res.precision_bits = A::kind == Arithmetic::Double ? 53 : (std::is_same_v<R, DInterval> ? 53 : o_.precision_bits);
    res.sequences = count_str(acc.sequences);
    res.classes = classes_;
    res.exact_merge_checks = stats_.exact_checks;
    res.hull_merges = stats_.hull_merges;
    res.pruned_mass = pruned_mass_;
    // H = -sum P log r; gradient and Hessian likewise, each divided by ln 2 for bits.
    R scale = o_.log2 ? R(R(-1) / A::ln2()) : R(-1);
    res.entropy = A::enclose(R(acc.hv * scale));
    // what pruning left out: at most mass * log|S0| (in the chosen base), times T + 1 for derivatives
    const double log_s = std::log(static_cast<double>(S_)) / (o_.log2 ? std::log(2.0) : 1.0);
    const double drop_h = pruned_mass_ > 0 ? std::nextafter(pruned_mass_ * (log_s * (1 + 1e-14)), INFINITY) : 0.0;
    const double drop_g = std::nextafter(drop_h * (o_.horizon + 1), INFINITY);
    if (pruned_mass_ > 0) {
      res.entropy = A::enclose(widened(R(acc.hv * scale), 0.0, drop_h));
    }
    for (std::size_t i = 0; i < acc.hg.size(); ++i)
      res.gradient.push_back(pruned_mass_ > 0 ? A::enclose(widened(R((acc.hg[i] + A::to_r(acc.pg[i])) * scale), -drop_g, drop_g))
                                              : A::enclose(R((acc.hg[i] + A::to_r(acc.pg[i])) * scale)));
    // the leaves add the upper triangle only (the Hessian is symmetric)
    const std::size_t D = static_cast<std::size_t>(D_);
    res.hessian.resize(acc.hh.size());
    for (std::size_t i = 0; i < D && hess_; ++i)
      for (std::size_t j = i; j < D; ++j) {
        res.hessian[i * D + j] = A::enclose(R((acc.hh[i * D + j] + A::to_r(acc.ph[i * D + j])) * scale));
        res.hessian[j * D + i] = res.hessian[i * D + j];
      }
    res.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return res;
  }

 private:
  const Model& m_;
  const Policy& p_;
  const EngineOptions& o_;
  int N_, nA_, nO_, S_, D_;
  bool grad_, hess_, hull_merge_ = false;
  double pruned_mass_ = 0;  // upper bound on the probability of the histories pruned
  // Interval forward vectors merge through a filter: equal fingerprints mod p, overlapping
  // intervals, then the exact rational vectors (recomputed along the stored path) decide.
  static constexpr bool kFiltered = std::is_same_v<F, DInterval> || std::is_same_v<F, Mpfi>;
  Operators<F> ops_;
  std::optional<Operators<Rational>> exact_ops_;
  std::optional<Operators<Zp>> modp_ops_;
  bool modp_ok_ = true;  // false when a model denominator is divisible by p: then nothing merges
  std::vector<std::vector<Factor<P>>> factor_;                    // [q][a]
  std::vector<std::vector<bool>> allowed_;                        // pi(a|q) != 0
  std::uint64_t classes_ = 0;
  MergeStats stats_;
  std::atomic<std::uint64_t> work_done_{0};
  double tree_nodes_;
  std::chrono::steady_clock::time_point start_ = std::chrono::steady_clock::now();

  double elapsed() const { return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count(); }

  // Tree mode: refuses once the run, projected from its rate so far (nodes cost alike), would
  // exceed --max-seconds.
  void guard_time(double done, double total, const char* what) const {
    const double so_far = elapsed();
    if (so_far < 2 || done <= 0) return;
    refuse_time(so_far * std::max(1.0, total / done), so_far, what);
  }
  void refuse_time(double projected, double so_far, const char* what) const {
    if (!(projected > o_.max_seconds) && !(so_far > o_.max_seconds)) return;
    std::ostringstream msg;
    msg << what << " at horizon " << o_.horizon << " is projected to take " << seconds_text(projected) << " ("
        << static_cast<long long>(so_far) << " s so far), over --max-seconds " << o_.max_seconds << "; "
        << (hess_ ? "" : "--mode bounds computes H and the gradient far faster (certified, wider enclosures), ")
        << "or raise --max-seconds";
    throw WorkRefused(msg.str());
  }

  void build_operators() {
    if constexpr (kFiltered) {
      exact_ops_.emplace(m_);
      modp_ops_.emplace(m_);
      for (const auto& row : m_.transition)
        for (const auto& x : row) modp_ok_ = modp_ok_ && Zp::of(x).has_value();
      for (const auto& rows : m_.emission)
        for (const auto& row : rows)
          for (const auto& x : row) modp_ok_ = modp_ok_ && Zp::of(x).has_value();
      for (const auto& x : m_.initial) modp_ok_ = modp_ok_ && Zp::of(x).has_value();
    }
  }

  void build_factors() {
    int nQ = p_.n_memory();
    std::vector<std::vector<P>> pi(nQ, std::vector<P>(nA_));
    if (p_.has_rational_probabilities()) {
      auto q = p_.rational_probabilities();
      for (int s = 0; s < nQ; ++s)
        for (int a = 0; a < nA_; ++a) pi[s][a] = A::from_q(q[s][a]);
    } else if constexpr (std::is_same_v<A, ExactArith>) {
      throw InputError(p_.file, "/parameterization",
                       "exact arithmetic needs rational probabilities, but softmax of these logits is irrational",
                       "use --arithmetic interval (certified) or give probabilities");
    } else {
      // Softmax enclosed in MPFI at a generous precision, then rounded outward into P.
      for (int s = 0; s < nQ; ++s) {
        std::vector<Mpfi> e(nA_);
        Mpfi sum = 0;
        for (int a = 0; a < nA_; ++a) {
          e[a] = boost::multiprecision::exp(mpfi_of(p_.values[s][a]));
          sum += e[a];
        }
        for (int a = 0; a < nA_; ++a) {
          Mpfi v = e[a] / sum;
          if constexpr (std::is_same_v<P, Mpfi>)
            pi[s][a] = v;
          else if constexpr (std::is_same_v<P, DInterval>)
            pi[s][a] = dinterval_of(v);
          else
            pi[s][a] = v.convert_to<double>();
        }
      }
    }
    factor_.assign(nQ, std::vector<Factor<P>>(nA_));
    allowed_.assign(nQ, std::vector<bool>(nA_));
    for (int s = 0; s < nQ; ++s)
      for (int b = 0; b < nA_; ++b) {
        Factor<P>& f = factor_[s][b];
        const auto& r = pi[s];
        f.v = r[b];
        allowed_[s][b] = !A::is_zero(r[b]);
        f.g.assign(nA_, P(0));
        f.h.assign(static_cast<std::size_t>(nA_) * nA_, P(0));
        for (int a = 0; a < nA_; ++a) f.g[a] = r[b] * (P(a == b ? 1 : 0) - r[a]);
        for (int a = 0; a < nA_; ++a)
          for (int c = 0; c < nA_; ++c)
            f.h[a * nA_ + c] = r[b] * (P(a == b ? 1 : 0) - r[a]) * (P(b == c ? 1 : 0) - r[c]) - r[b] * r[c] * (P(a == c ? 1 : 0) - r[a]);
      }
  }

  JetP unit_jet() const {
    JetP u;
    u.v = P(1);
    return u;
  }

  // u <- u * pi(b | q), by the product rule (new values use the old gradient).
  void mul_factor(JetP& u, int q, int b) const {
    const Factor<P>& f = factor_[q][b];
    const int base = q * nA_;
    if (grad_) {
      auto it = std::lower_bound(u.sup.begin(), u.sup.end(), base);
      if (it == u.sup.end() || *it != base) {
        std::vector<int> sup = u.sup;
        for (int a = 0; a < nA_; ++a) sup.push_back(base + a);
        std::sort(sup.begin(), sup.end());
        jet_extend(u, sup, hess_);
        it = std::lower_bound(u.sup.begin(), u.sup.end(), base);
      }
      const std::size_t b0 = static_cast<std::size_t>(it - u.sup.begin());  // row q's block: b0 .. b0+nA-1
      const std::size_t n = u.sup.size();
      if (hess_) {
        for (auto& x : u.h) x *= f.v;
        for (std::size_t i = 0; i < n; ++i) {
          if (A::is_zero(u.g[i])) continue;
          for (int a = 0; a < nA_; ++a) {
            fma_into(u.h[i * n + b0 + a], u.g[i], f.g[a]);
            fma_into(u.h[(b0 + a) * n + i], u.g[i], f.g[a]);
          }
        }
        for (int a = 0; a < nA_; ++a)
          for (int c = 0; c < nA_; ++c) fma_into(u.h[(b0 + a) * n + b0 + c], u.v, f.h[a * nA_ + c]);
      }
      for (auto& x : u.g) x *= f.v;
      for (int a = 0; a < nA_; ++a) fma_into(u.g[b0 + a], u.v, f.g[a]);
    }
    u.v *= f.v;
  }

  bool step(const std::vector<F>& alpha, int a, int o, std::vector<F>& out) const { return ops_.step(alpha, a, o, out); }
  bool leaf_vector(const std::vector<F>& alpha, int a, int o, std::vector<F>& f) const {
    return ops_.leaf_vector(alpha, a, o, f);
  }
  std::vector<F> initial_alpha() const { return ops_.initial; }

  // The definition of H, differentiated as jets. u is the policy weight of the history (or a
  // class of histories with proportional futures), f the emission-side factor per s0, so
  // P(s0_k, y) = u * f_k and P(y) = u * sum_k f_k. Adds sum_k P log(P / P(y)) and its derivatives.
  // With `shared` set, leaves with the same weight jet u (the observations after one action)
  // add their sum_k f_k log r_k there, and add_log_terms(u, *shared) is applied once for all.
  void leaf_contribution(const JetP& u, const std::vector<F>& fv, Count sequences, Accumulator<A>& acc,
                         R* shared = nullptr) const {
    acc.sequences += sequences;
    // Scratch reused across leaves: allocating n^2 numbers per leaf cost more than the arithmetic.
    thread_local std::vector<P> f, pyg, rg, lg, lh;
    f.resize(S_);
    P fy(0);
    for (int k = 0; k < S_; ++k) {
      f[k] = FT::template to_p<A>(fv[k]);
      fy += f[k];
    }
    const std::vector<int>& L = u.sup;
    const std::size_t n = grad_ ? L.size() : 0, D = static_cast<std::size_t>(D_);
    const std::vector<P>& ug = u.g;
    const std::vector<P>& uh = u.h;
    const P pyv = u.v * fy;
    pyg.resize(n);
    rg.resize(n);
    lg.resize(n);
    if (lh.size() < uh.size()) lh.resize(uh.size());
    bool pyg_ready = false;  // P(y)' = u' f_y, needed only when the posterior's derivative is not 0
    // sum_k f_k log r_k multiplies u's gradient and Hessian in the pk' log r and pk'' log r terms
    // (distributivity: sum_k (u' f_k) log r_k = u' sum_k f_k log r_k), so they cost n and n^2
    // per leaf, not per s0.
    R flogr(0);
    for (int k = 0; k < S_; ++k) {
      if (FT::is_zero(fv[k])) continue;  // P(s0, y) = 0 identically: no term
      // P(s0_k, y) as a jet: u times the constant f_k
      const P pkv = u.v * f[k];
      // r = P(s0|y) = pk / py as a jet, from pk = r * py by the product rule
      const P rv = f[k] / fy;  // = pk / py without u's width entering twice
      const R logr = A::log(rv);
      add_mul_pr<A>(acc.hv, pkv, logr);
      if (!grad_) continue;
      add_mul_pr<A>(flogr, f[k], logr);
      // r' = (pk' - r py') / py, with pk' = u' f_k and py' = u' f_y: r' = u' (f_k - r f_y) / py
      const P d = f[k] - rv * fy;
      const bool d0 = A::is_zero(d);
      bool rg0 = true;
      for (std::size_t i = 0; i < n; ++i) {
        if (d0)
          rg[i] = 0;
        else
          rg[i] = ug[i] * d / pyv;
        lg[i] = rg[i] / rv;  // (log r)' = r' / r
        rg0 = rg0 && A::is_zero(rg[i]);
      }
      // r'' = (u'' (f_k - r f_y) - r' py'^T - py' r'^T) / py;  (log r)'' = r'' / r - (log r)' (log r)'^T
      if (hess_ && !(d0 && rg0) && !pyg_ready) {
        for (std::size_t i = 0; i < n; ++i) pyg[i] = ug[i] * fy;
        pyg_ready = true;
      }
      if (hess_ && !(d0 && rg0))
        for (std::size_t i = 0; i < n; ++i)
          for (std::size_t j = i; j < n; ++j) {
            P rh = (uh[i * n + j] * d - rg[i] * pyg[j] - pyg[i] * rg[j]) / pyv;
            lh[i * n + j] = rh / rv - lg[i] * lg[j];
          }
      // (pk log r)' = pk' log r + pk (log r)';  '' = pk'' log r + pk' (log r)'^T + (log r)' pk'^T + pk (log r)''
      if (!rg0)
        for (std::size_t i = 0; i < n; ++i) fma_into(acc.pg[L[i]], pkv, lg[i]);
      if (hess_ && !(d0 && rg0))
        for (std::size_t i = 0; i < n; ++i)
          for (std::size_t j = i; j < n; ++j)  // upper triangle; mirrored in run()
            acc.ph[L[i] * D + L[j]] += ug[i] * f[k] * lg[j] + lg[i] * ug[j] * f[k] + pkv * lh[i * n + j];
    }
    if (shared)
      *shared += flogr;
    else
      add_log_terms(u, flogr, acc);
  }

  // acc += u' * flogr and u'' * flogr (upper triangle): the pk' log r and pk'' log r terms.
  void add_log_terms(const JetP& u, const R& flogr, Accumulator<A>& acc) const {
    if (!grad_) return;
    const std::vector<int>& L = u.sup;
    const std::size_t n = L.size(), D = static_cast<std::size_t>(D_);
    for (std::size_t i = 0; i < n; ++i)
      if (!A::is_zero(u.g[i])) add_mul_pr<A>(acc.hg[L[i]], u.g[i], flogr);
    if (hess_)
      for (std::size_t i = 0; i < n; ++i)
        for (std::size_t j = i; j < n; ++j)
          if (!A::is_zero(u.h[i * n + j])) add_mul_pr<A>(acc.hh[L[i] * D + L[j]], u.h[i * n + j], flogr);
  }

  void check_interrupt() const {
    if (interrupt_requested()) throw Interrupted();
  }

  void report(double fraction, const std::string& stage) const {
    if (o_.progress) o_.progress(fraction, stage);
  }

  // ---------------- tree mode: depth first, streaming, memory O(T x model) ----------------
  struct Node {
    int depth, q;
    std::vector<F> alpha;
    JetP u;
  };

  void dfs(int depth, int q, const std::vector<F>& alpha, const JetP& u, Accumulator<A>& acc) {
    if ((++work_done_ & 1023u) == 0) {
      check_interrupt();
      guard_time(static_cast<double>(work_done_.load()), tree_nodes_, "tree mode");
    }
    // Per-depth scratch (jets and vectors are assigned, reusing their limbs, not reallocated).
    thread_local std::vector<JetP> weights;
    thread_local std::vector<std::vector<F>> children;
    // Sized once for the whole horizon: a resize in a nested call would move what callers hold.
    if (weights.size() < static_cast<std::size_t>(o_.horizon) + 1) {
      weights.resize(o_.horizon + 1);
      children.resize(o_.horizon + 1);
    }
    std::vector<F>& child = children[depth];
    for (int a = 0; a < nA_; ++a) {
      if (!allowed_[q][a]) continue;
      JetP& ua = weights[depth];
      ua = u;
      mul_factor(ua, q, a);
      if (depth == o_.horizon) {
        R shared(0);  // the observations after action a share the weight jet ua
        for (int o = 0; o < nO_; ++o)
          if (leaf_vector(alpha, a, o, child)) leaf_contribution(ua, child, 1, acc, &shared);
        add_log_terms(ua, shared, acc);
        continue;
      }
      for (int o = 0; o < nO_; ++o)
        if (step(alpha, a, o, child)) dfs(depth + 1, p_.next[q][o], child, ua, acc);
    }
  }

  // Runs fn(i) for i in [0, n) on the worker threads; exceptions are rethrown on the caller.
  template <class Fn>
  void parallel_for(std::size_t n, Fn fn) {
    int threads = std::max(1, std::min<int>(o_.threads, static_cast<int>(n)));
    std::atomic<std::size_t> next{0};
    std::exception_ptr error;
    std::mutex error_mutex;
    auto worker = [&] {
      for (;;) {
        std::size_t i = next.fetch_add(1);
        if (i >= n) return;
        try {
          fn(i);
        } catch (...) {
          std::lock_guard<std::mutex> lock(error_mutex);
          if (!error) error = std::current_exception();
          next.store(n);
          return;
        }
      }
    };
    if (threads == 1) {
      worker();
    } else {
      std::vector<std::thread> pool;
      for (int t = 0; t < threads; ++t) pool.emplace_back(worker);
      for (auto& th : pool) th.join();
    }
    if (error) std::rethrow_exception(error);
  }

  void run_tree(Accumulator<A>& acc) {
    // Split by prefix into a fixed task list (independent of the thread count, so that every
    // thread count adds the same partial sums in the same order).
    std::vector<Node> tasks;
    tasks.push_back(Node{0, 0, initial_alpha(), unit_jet()});
    while (tasks.size() < 8 && tasks.front().depth < o_.horizon) {
      std::vector<Node> next;
      std::vector<F> child;
      for (const Node& n : tasks)
        for (int a = 0; a < nA_; ++a) {
          if (!allowed_[n.q][a]) continue;
          JetP ua = n.u;
          mul_factor(ua, n.q, a);
          for (int o = 0; o < nO_; ++o)
            if (step(n.alpha, a, o, child)) next.push_back(Node{n.depth + 1, p_.next[n.q][o], child, ua});
        }
      tasks.swap(next);
      if (tasks.empty()) break;
    }
    std::vector<Accumulator<A>> parts(tasks.size());
    std::atomic<std::size_t> finished{0};
    auto t0 = std::chrono::steady_clock::now();
    parallel_for(tasks.size(), [&](std::size_t i) {
      parts[i].init(D_, grad_, hess_);
      dfs(tasks[i].depth, tasks[i].q, tasks[i].alpha, tasks[i].u, parts[i]);
      std::size_t done = ++finished;
      if (o_.progress && std::chrono::steady_clock::now() - t0 > std::chrono::milliseconds(200))
        report(static_cast<double>(done) / tasks.size(), "tree");
    });
    for (auto& part : parts) acc.add(part);
    classes_ = work_done_.load();
  }

  // ---------------- merged mode: level by level, histories with proportional futures merge ----------------
  // The filtered key of an interval class (empty unless kFiltered).
  struct Fingerprint {
    std::vector<Zp> fp;                 // the exact normalised vector modulo p
    std::vector<std::uint16_t> path;    // a*nO+o per step: recomputes the exact vector on demand
    bool mergeable = true;              // false when the fingerprint does not exist
  };

  struct Class {
    int q;
    std::vector<F> alpha;  // normalised: entries sum to 1
    JetP u;                // sum over merged histories of (policy weight x scale)
    Count count;           // number of merged histories
    std::size_t hash;
    Fingerprint key;
    mutable std::shared_ptr<const std::vector<Rational>> exact;  // lazily, for the filter's fallback
  };

  // The exact normalised vector of a path from the root (the filter's fallback).
  std::vector<Rational> exact_vector(const std::vector<std::uint16_t>& path, bool leaf) const {
    std::vector<Rational> v = exact_ops_->initial, next;
    for (std::size_t t = 0; t < path.size(); ++t) {
      int a = path[t] / nO_, o = path[t] % nO_;
      if (leaf && t + 1 == path.size())
        exact_ops_->leaf_vector(v, a, o, next);
      else
        exact_ops_->step(v, a, o, next);
      v.swap(next);
    }
    Rational sum = 0;
    for (const auto& x : v) sum += x;
    for (auto& x : v)
      if (x != 0) x /= sum;
    return v;
  }

  // The interval filter of two forward vectors, as a predicate: False when some entries are
  // disjoint (the exact vectors differ there), Unknown otherwise. (Overlap never proves
  // equality, so it never answers True.)
  static Uncertain intervals_equal(const std::vector<F>& a, const std::vector<F>& b) {
    for (std::size_t i = 0; i < a.size(); ++i)
      if (!FT::overlap(a[i], b[i])) return Uncertain::False;
    return Uncertain::Unknown;
  }

  // Whether a new child equals an existing class, CGAL's Filtered_predicate shape: equal
  // fingerprints mod p (necessary), then the interval filter, and only where it cannot decide
  // the exact vectors (certified merging with interval forward vectors).
  bool filtered_same(const Class& e, const std::vector<F>& alpha, const Fingerprint& key, bool leaf,
                     MergeStats& stats) const {
    if (!e.key.mergeable || !key.mergeable || e.key.fp != key.fp) return false;
    if (hull_merge_) {
      ++stats.hull_merges;
      return true;
    }
    switch (intervals_equal(e.alpha, alpha)) {
      case Uncertain::False: ++stats.filtered; return false;
      case Uncertain::True: return true;
      case Uncertain::Unknown: break;
    }
    ++stats.exact_checks;
    if (!e.exact) e.exact = std::make_shared<const std::vector<Rational>>(exact_vector(e.key.path, leaf));
    return *e.exact == exact_vector(key.path, leaf);
  }

  static std::size_t class_bytes(const Class& c) {
    std::size_t b = sizeof(Class) + 64 /* hash index */ + c.u.sup.size() * sizeof(int) + bytes_of(c.u.v);
    for (const auto& x : c.alpha) b += bytes_of(x);
    for (const auto& x : c.u.g) b += bytes_of(x);
    for (const auto& x : c.u.h) b += bytes_of(x);
    return b;
  }

  struct Level {
    const Engine* engine = nullptr;
    bool leaf = false;  // the leaf level: vectors over S0 only
    MergeStats stats;
    bool hess = false;
    std::size_t bytes = 0;  // approximate heap bytes held
    std::vector<Class> classes;
    std::unordered_multimap<std::size_t, std::size_t> index;
    // Adds s * w to the class (q, alpha), creating it when new; keys compare exactly in certified runs.
    void insert(int q, std::vector<F>&& alpha, std::size_t hash, Count count, const JetP& w, const P& s,
                Fingerprint&& key) {
      auto range = index.equal_range(hash);
      for (auto it = range.first; it != range.second; ++it) {
        Class& e = classes[it->second];
        if (e.q != q || e.alpha.size() != alpha.size()) continue;
        bool same = true;
        if constexpr (kFiltered) {
          same = engine->filtered_same(e, alpha, key, leaf, stats);
        } else {
          for (std::size_t i = 0; i < e.alpha.size() && same; ++i) same = FT::same_key(e.alpha[i], alpha[i]);
        }
        if (!same) continue;
        if constexpr (kFiltered)
          if (engine->hull_merge_)
            for (std::size_t i = 0; i < e.alpha.size(); ++i) FT::hull_into(e.alpha[i], alpha[i]);
        jet_axpy(e.u, w, s, hess);
        e.count += count;
        return;
      }
      Class c{q, std::move(alpha), w, count, hash, std::move(key), nullptr};
      jet_scale(c.u, s);
      index.emplace(hash, classes.size());
      bytes += class_bytes(c);
      classes.push_back(std::move(c));
    }
  };

  // Normalises v in place and returns the scale (sum of entries), with the key's hash
  // (from the fingerprint, normalised too, when kFiltered).
  // point_scale (hull merging only): divide by a point near the sum instead of the enclosed sum.
  // The scale multiplies the weights, so the class still stands for exactly the same products,
  // and the vector does not inherit the sum's width (an interval divided by an interval that
  // depends on it widens at every level).
  static F normalise(std::vector<F>& v, int q, std::size_t& hash, Fingerprint& key, bool point_scale = false) {
    F s = FT::from_q(Rational(0));
    for (const auto& x : v) s += x;
    if constexpr (kFiltered)
      if (point_scale) {
        F mid = FT::midpoint(s);
        if (!FT::is_zero(mid) && std::isfinite(upper_of(mid))) s = mid;
      }
    hash = std::hash<int>()(q) * hash::kGolden;
    for (auto& x : v)
      if (!FT::is_zero(x)) x /= s;
    if constexpr (kFiltered) {
      Zp sum{0};
      for (const auto& x : key.fp) sum += x;
      key.mergeable = key.mergeable && sum.v != 0;
      if (key.mergeable) {
        Zp inv = sum.inverse();
        for (auto& x : key.fp) x *= inv;
      }
      for (const auto& x : key.fp) hash = hash::fnv_step(hash, x.v);
    } else {
      for (const auto& x : v) hash = hash::fnv_step(hash, FT::hash(x));
    }
    return s;
  }

  // Refuses as soon as the classes so far, plus the current level's size for each level still
  // to come (a projection: levels rarely shrink), exceed --max-work; as soon as the levels
  // held exceed the memory budget; or when the time projected from that class count does.
  void guard_classes(int depth, std::size_t in_level, std::size_t held_bytes) {
    const double done = static_cast<double>(classes_ + in_level);
    const double projected = done + static_cast<double>(in_level) * std::max(0, o_.horizon - depth);
    std::ostringstream msg;
    if (projected > o_.max_work) {
      msg << "merged enumeration at horizon " << o_.horizon << " is projected to need " << projected << " classes ("
          << in_level << " at depth " << depth << "), over --max-work " << o_.max_work << "; a horizon below " << depth
          << " fits, " << (hess_ ? "" : "or --mode bounds (H and the gradient), ") << "or raise --max-work";
      throw WorkRefused(msg.str());
    }
    if (static_cast<double>(held_bytes) > max_memory_) {
      msg << "merged enumeration at horizon " << o_.horizon << " holds " << held_bytes / 1048576 << " MiB at depth "
          << depth << " (" << in_level << " classes), over the memory budget of "
          << static_cast<long long>(max_memory_ / 1048576) << " MiB; a horizon below " << depth
          << " fits, " << (hess_ ? "" : "or --mode bounds (H and the gradient, little memory), ") << "or raise --max-memory";
      throw WorkRefused(msg.str());
    }
    // time: the levels done, this one at its rate so far, the rest growing (projection.hpp)
    const double level_seconds = elapsed() - level_start_;
    if (elapsed() >= 1) refuse_time(levels_.total(within_, level_seconds), elapsed(), "merged enumeration");
  }
  double max_memory_ = 0;
  LevelProjection levels_{1};  // merged mode: one level per depth (the last with the leaves)
  double level_start_ = 0;     // elapsed() when the current level began
  double within_ = 0;          // how much of the current level is done, 0..1

  void begin_level() { level_start_ = elapsed(); within_ = 0; }
  void end_level(std::size_t size) { levels_.level_done(elapsed() - level_start_, static_cast<double>(size)); }

  // Certified truncation: drops the lightest classes of a level while their total probability
  // stays within this level's share of --prune-mass. Every history below a dropped class has
  // 0 <= H(S0|Y=y) <= log|S0| and |d log P(y)/d theta| <= T + 1, so what was dropped adds at
  // most mass * log|S0| to H and mass * log|S0| * (T + 1) to each gradient entry; run() widens
  // the enclosures by exactly that.
  void prune(Level& level, int levels_left) {
    const double budget = (o_.prune_mass - pruned_mass_) / std::max(1, levels_left);
    if (!(budget > 0)) return;
    const std::size_t n = level.classes.size();
    std::vector<double> mass(n);
    std::vector<std::size_t> order(n);
    for (std::size_t i = 0; i < n; ++i) {
      mass[i] = upper_of(level.classes[i].u.v);
      order[i] = i;
    }
    std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return mass[a] != mass[b] ? mass[a] < mass[b] : a < b; });
    std::vector<char> drop(n, 0);
    double used = 0;
    for (std::size_t k : order) {
      const double next_used = std::nextafter(used + mass[k], INFINITY);
      if (next_used > budget) break;
      used = next_used;
      drop[k] = 1;
    }
    if (used == 0) return;
    std::vector<Class> kept;
    kept.reserve(n);
    std::size_t bytes = 0;
    for (std::size_t i = 0; i < n; ++i)
      if (!drop[i]) {
        bytes += class_bytes(level.classes[i]);
        kept.push_back(std::move(level.classes[i]));
      }
    level.classes.swap(kept);
    level.index.clear();
    level.bytes = bytes;
    pruned_mass_ = std::nextafter(pruned_mass_ + used, INFINITY);
  }

  // The children of every class of `cur` (one step; `last`: the leaf step), merged into a new
  // level. With partitions > 1 only the children whose hash falls in `part` are kept: the
  // level is then built in several passes, each holding a share of it.
  Level expand_level(const Level& cur, int depth, bool last, std::size_t partitions, std::size_t part) {
    constexpr std::size_t kChunk = 32;  // fixed: results do not depend on the thread count
    Level next;
    next.hess = hess_;
    next.engine = this;
    next.leaf = last;
    std::size_t n = cur.classes.size();
    // Batches of parents, each expanded in parallel and merged in parent order (so the batch
    // size changes nothing in the result); small at first, so that the guards and the progress
    // see a slow level early, doubled while a batch takes under a tenth of a second.
    std::size_t batch = kChunk * 4;
    double batch_seconds = 0;
    for (std::size_t b0 = 0; b0 < n; b0 += batch) {
      if (b0 > 0 && batch < kChunk * 64 && batch_seconds < 0.1) batch *= 2;
      const double batch_start = elapsed();
      std::size_t b1 = std::min(n, b0 + batch);
      std::size_t chunks = (b1 - b0 + kChunk - 1) / kChunk;
      // Parallel: the children's normalised vectors and the weight jet of each (parent, action);
      // sequential, in parent order: merging, so that sums do not depend on the thread count.
      struct Child {
        int q;
        std::vector<F> alpha;
        P scale;
        std::size_t weight;  // index into the chunk's weights
        Count count;
        std::size_t hash;
        Fingerprint key;
      };
      std::vector<std::vector<Child>> out(chunks);
      std::vector<std::vector<JetP>> weights(chunks);
      parallel_for(chunks, [&](std::size_t c) {
        check_interrupt();
        std::vector<F> child;
        std::vector<Zp> child_fp;
        for (std::size_t i = b0 + c * kChunk; i < std::min(b1, b0 + (c + 1) * kChunk); ++i) {
          const Class& cl = cur.classes[i];
          for (int a = 0; a < nA_; ++a) {
            if (!allowed_[cl.q][a]) continue;
            JetP ua = cl.u;
            mul_factor(ua, cl.q, a);
            bool used = false;
            for (int o = 0; o < nO_; ++o) {
              bool any = last ? leaf_vector(cl.alpha, a, o, child) : step(cl.alpha, a, o, child);
              if (!any) continue;
              int q2 = last ? 0 : p_.next[cl.q][o];  // a leaf's future is empty: only its posterior matters
              Child c2{q2, child, P(0), weights[c].size(), cl.count, 0, {}};
              if constexpr (kFiltered) {
                if (last)
                  modp_ops_->leaf_vector(cl.key.fp, a, o, child_fp);
                else
                  modp_ops_->step(cl.key.fp, a, o, child_fp);
                c2.key.fp = child_fp;
                if (!hull_merge_) {  // the path recomputes exact vectors; hull merging needs none
                  c2.key.path = cl.key.path;
                  c2.key.path.push_back(static_cast<std::uint16_t>(a * nO_ + o));
                }
                c2.key.mergeable = cl.key.mergeable;
              }
              c2.scale = FT::template to_p<A>(normalise(c2.alpha, q2, c2.hash, c2.key, hull_merge_));
              if (partitions > 1 && (c2.hash >> 7) % partitions != part) continue;
              out[c].push_back(std::move(c2));
              used = true;
            }
            if (used) weights[c].push_back(std::move(ua));
          }
        }
      });
      for (std::size_t c = 0; c < chunks; ++c)
        for (auto& c2 : out[c])
          next.insert(c2.q, std::move(c2.alpha), c2.hash, c2.count, weights[c][c2.weight], c2.scale, std::move(c2.key));
      within_ = within_lo_ + (within_hi_ - within_lo_) * static_cast<double>(b1) / n;
      guard_classes(depth + 1, next.classes.size() * partitions, cur.bytes + next.bytes);
      report(levels_.fraction(within_, elapsed() - level_start_),
             "depth " + std::to_string(depth) + (partitions > 1 ? " part " + std::to_string(part + 1) + "/" + std::to_string(partitions) : ""));
      batch_seconds = elapsed() - batch_start;
    }
    stats_.filtered += next.stats.filtered;
    stats_.exact_checks += next.stats.exact_checks;
    stats_.hull_merges += next.stats.hull_merges;
    return next;
  }

  // The leaf classes' contributions, in fixed chunks (sums do not depend on the thread count).
  void add_leaves(const Level& leaves, Accumulator<A>& acc) {
    // Each chunk of leaves has its own accumulator (D^2 entries with the Hessian), so the leaf
    // chunks are large; their size is fixed, so the sums do not depend on the thread count.
    constexpr std::size_t kLeafChunk = 1024;
    std::size_t n = leaves.classes.size();
    std::size_t chunks = (n + kLeafChunk - 1) / kLeafChunk;
    // At most kLeafBatch accumulators live at once; each batch is added in chunk order.
    constexpr std::size_t kLeafBatch = 8;
    std::vector<Accumulator<A>> parts(std::min(chunks, kLeafBatch));
    for (std::size_t c0 = 0; c0 < chunks; c0 += kLeafBatch) {
      std::size_t count = std::min(kLeafBatch, chunks - c0);
      parallel_for(count, [&](std::size_t b) {
        check_interrupt();
        const std::size_t c = c0 + b;
        parts[b] = Accumulator<A>();
        parts[b].init(D_, grad_, hess_);
        for (std::size_t i = c * kLeafChunk; i < std::min(n, (c + 1) * kLeafChunk); ++i)
          leaf_contribution(leaves.classes[i].u, leaves.classes[i].alpha, leaves.classes[i].count, parts[b]);
      });
      for (std::size_t b = 0; b < count; ++b) acc.add(parts[b]);
    }
  }

  double within_lo_ = 0, within_hi_ = 1;  // the share of the current level an expand_level call covers

  void run_merged(Accumulator<A>& acc) {
    const int T = o_.horizon;
    max_memory_ = o_.max_memory > 0 ? o_.max_memory : default_max_memory();
    levels_ = LevelProjection(std::max(1, T));
    begin_level();
    Level cur;
    cur.hess = hess_;
    cur.engine = this;
    {
      std::vector<F> alpha = initial_alpha();
      std::size_t hash = 0;
      Fingerprint key;
      if constexpr (kFiltered) {
        key.fp = modp_ops_->initial;
        key.mergeable = modp_ok_;
      }
      normalise(alpha, 0, hash, key);  // mu0 already sums to 1
      cur.insert(0, std::move(alpha), hash, 1, unit_jet(), P(1), std::move(key));
    }
    // Levels 1 .. T - 1 in full; level T (the largest one kept) in hash partitions sized to the
    // memory budget, each expanded to its leaves and added before the next is built.
    std::size_t prev_size = 0;  // level T - 2's size, for the projection of level T
    for (int depth = 0; depth + 1 < T; ++depth) {
      classes_ += cur.classes.size();
      Level next = expand_level(cur, depth, false, 1, 0);
      if (o_.prune_mass > 0) prune(next, T - depth);
      prev_size = cur.classes.size();
      cur = std::move(next);
      end_level(cur.classes.size());
      begin_level();
    }
    if (T == 0) {
      classes_ += cur.classes.size();
      Level leaves = expand_level(cur, 0, true, 1, 0);
      classes_ += leaves.classes.size();
      add_leaves(leaves, acc);
      return;
    }
    classes_ += cur.classes.size();
    // level T projected from the growth of the last step (level T-1 over level T-2)
    const double growth = prev_size > 0 ? static_cast<double>(cur.classes.size()) / prev_size : 1.0;
    const double per_class = cur.classes.empty() ? 0.0 : static_cast<double>(cur.bytes) / cur.classes.size();
    // with a margin: a level's growth is not constant, and the leaves of a part are held too
    const double projected = 1.5 * growth * static_cast<double>(cur.bytes) + per_class;
    const double room = std::max(0.2 * max_memory_, 0.7 * max_memory_ - static_cast<double>(cur.bytes));
    const std::size_t partitions = std::min<std::size_t>(64, std::max<std::size_t>(1, static_cast<std::size_t>(std::ceil(projected / room))));
    for (std::size_t part = 0; part < partitions; ++part) {
      within_lo_ = static_cast<double>(part) / partitions;
      within_hi_ = (part + 0.5) / partitions;
      Level level_t = expand_level(cur, T - 1, false, partitions, part);
      if (o_.prune_mass > 0) prune(level_t, static_cast<int>(partitions - part));
      classes_ += level_t.classes.size();
      within_lo_ = within_hi_;
      within_hi_ = (part + 1.0) / partitions;
      Level leaves = expand_level(level_t, T, true, 1, 0);
      level_t = Level();
      classes_ += leaves.classes.size();
      add_leaves(leaves, acc);
    }
  }
};

}  // namespace


WorkEstimate estimate_work(const Model& m, const Policy& p, int horizon, double cap) {
  const int N = m.n_states(), S = static_cast<int>(m.initial_support.size());
  std::vector<std::vector<bool>> allowed(p.n_memory(), std::vector<bool>(m.n_actions(), true));
  if (p.param == Parameterization::Probabilities)
    for (int q = 0; q < p.n_memory(); ++q)
      for (int a = 0; a < m.n_actions(); ++a) allowed[q][a] = p.values[q][a] != 0;
  // Zero pattern propagation: P(y) > 0 exactly when the supports say so (all terms >= 0).
  using Key = std::pair<int, std::vector<bool>>;
  std::map<Key, long double> cur;
  std::vector<bool> sup(static_cast<std::size_t>(S) * N, false);
  for (int k = 0; k < S; ++k) sup[k * N + m.initial_support[k]] = true;
  cur[{0, sup}] = 1;
  WorkEstimate w;
  w.sequences_per_depth.push_back(1);
  long double crude_factor = 1;
  for (int depth = 0; depth <= horizon; ++depth) {
    std::map<Key, long double> next;
    long double total = 0;
    for (const auto& [key, count] : cur)
      for (int a = 0; a < m.n_actions(); ++a) {
        if (!allowed[key.first][a]) continue;
        for (int o = 0; o < m.n_obs(); ++o) {
          std::vector<bool> s2(sup.size(), false);
          bool any = false;
          for (int k = 0; k < S; ++k)
            for (int j = 0; j < N; ++j) {
              if (!key.second[k * N + j] || m.emission[j][a][o] == 0) continue;
              if (depth == horizon) {
                any = true;
                continue;
              }
              for (int i = 0; i < N; ++i)
                if (m.transition[j][i] != 0) s2[k * N + i] = true, any = true;
            }
          if (!any) continue;
          total += count;
          if (depth < horizon) next[{p.next[key.first][o], s2}] += count;
        }
      }
    w.sequences_per_depth.push_back(total);
    if ((next.size() > cap || total > 1e30L) && depth < horizon) {
      // Too many patterns to finish exactly: bound the rest by full branching.
      w.exact = false;
      crude_factor = static_cast<long double>(m.n_actions()) * m.n_obs();
      long double t = total;
      for (int d = depth + 1; d <= horizon; ++d) {
        t *= crude_factor;
        w.sequences_per_depth.push_back(t);
      }
      break;
    }
    cur.swap(next);
  }
  for (std::size_t d = 0; d + 1 < w.sequences_per_depth.size(); ++d) w.tree_nodes += w.sequences_per_depth[d];
  return w;
}

namespace {
Mode choose_mode(const Model& m, const Policy& p, const EngineOptions& opts, const WorkEstimate& w) {
  if (!w.exact || static_cast<double>(w.tree_nodes) > opts.max_work) return Mode::Merged;
  EngineOptions probe;
  probe.horizon = std::min(opts.horizon, kAutoProbeDepth);
  probe.arithmetic = Arithmetic::Double;
  probe.mode = Mode::Merged;
  probe.gradient = false;
  probe.threads = 1;
  WorkEstimate pw = estimate_work(m, p, probe.horizon);
  EngineResult r = Engine<DoubleArith, double>(m, p, probe, 0).run();
  // a merged class costs about three tree nodes (denser jets, merging): merge when it saves 5x
  return static_cast<double>(r.classes) * 5 <= static_cast<double>(pw.tree_nodes + pw.sequences_per_depth.back())
             ? Mode::Merged
             : Mode::Tree;
}
}  // namespace

namespace {
// plan_mode with the work estimate of the full horizon already made (evaluate() has it).
ModePlan plan_with(const Model& m, const Policy& p, const EngineOptions& opts, const WorkEstimate& w) {
  ModePlan plan;
  const int T = opts.horizon;
  plan.mode = opts.mode == Mode::Tree || opts.mode == Mode::Merged ? opts.mode
              : opts.prune_mass > 0                                ? Mode::Merged
                                                                   : choose_mode(m, p, opts, w);
  // a tree over --max-work is refused by evaluate() from its exact node count, more precisely
  // than any projection
  if (T <= 0 || (plan.mode == Mode::Tree && (!w.exact || static_cast<double>(w.tree_nodes) > opts.max_work))) return plan;
  const char* what = plan.mode == Mode::Tree ? "tree mode" : "merged enumeration";
  EngineOptions c = opts;
  c.mode = plan.mode;
  c.progress = {};
  c.max_seconds = 1e9;  // the plan's own projection decides
  HorizonProbe probe;
  int tried = 0;
  try {
    probe = probe_horizons(T, [&](int h) {
      c.horizon = tried = h;
      const EngineResult r = evaluate(m, p, c);
      return std::make_pair(r.seconds, static_cast<double>(r.classes));
    });
  } catch (const WorkRefused& e) {
    plan.fits = false;
    plan.fits_horizon = tried - 1;
    plan.over = e.what();
    plan.budget = "the budget";
    return plan;
  }
  const int h = probe.horizon;
  const LevelProjection& levels = probe.levels;
  auto work = [&](int k) {  // tree mode: node expansions and leaves at horizon k
    long double n = 0;
    for (int d = 0; d <= k + 1 && d < static_cast<int>(w.sequences_per_depth.size()); ++d) n += w.sequences_per_depth[d];
    return static_cast<double>(n);
  };
  if (plan.mode == Mode::Tree) {
    const double rate = probe.seconds / std::max(1.0, work(h));
    plan.projected_seconds = rate * work(T);
    for (int k = 0; k <= T && rate * work(k) <= opts.max_seconds; ++k) plan.fits_horizon = k;
  } else {
    plan.projected_seconds = probe.projected(T);
    plan.fits_horizon = levels.levels_fitting(opts.max_seconds, 0, 0) - 1;
  }
  // merged: the classes projected level by level with the last size ratio, against --max-work
  int work_fits = T;
  if (plan.mode == Mode::Merged) {
    double classes = probe.size, level = levels.last_size();
    for (int k = h + 1; k <= T && work_fits == T; ++k) {
      level *= levels.size_growth();
      classes += level;
      if (classes > opts.max_work) work_fits = k - 1;
    }
  }
  if (work_fits < T) {
    std::ostringstream msg;
    msg << "merged enumeration at horizon " << T << " is projected to need more than " << opts.max_work
        << " classes (from runs up to horizon " << h << "), over --max-work " << opts.max_work;
    plan.over = msg.str();
    plan.budget = "--max-work";
    plan.fits = false;
    plan.fits_horizon = std::min(work_fits, plan.fits_horizon);
  } else if (plan.projected_seconds > opts.max_seconds) {
    std::ostringstream msg;
    msg << what << " at horizon " << T << " is projected to take " << seconds_text(plan.projected_seconds)
        << " (from runs up to horizon " << h << "), over --max-seconds " << opts.max_seconds;
    plan.over = msg.str();
    plan.budget = "--max-seconds";
    plan.fits = false;
  }
  return plan;
}
}  // namespace

ModePlan plan_mode(const Model& m, const Policy& p, const EngineOptions& opts) {
  return plan_with(m, p, opts, estimate_work(m, p, std::max(0, opts.horizon)));
}

std::string plan_refusal(const ModePlan& plan, const std::string& alternative) {
  return plan.over + "; " + (plan.fits_horizon >= 0 ? "horizon " + std::to_string(plan.fits_horizon) + " fits, or " : "") +
         alternative + ", or raise " + plan.budget;
}

namespace {
// Mode::Bounds: H by the directed-rounding inductions of bounds.hpp.
EngineResult evaluate_bounds(const Model& m, const Policy& p, const EngineOptions& opts) {
  if (opts.hessian) throw InputError("", "--mode", "bounds mode has no Hessian", "drop --hessian, or use --mode merged");
  if (opts.arithmetic == Arithmetic::Exact)
    throw InputError("", "--mode", "bounds mode rounds doubles, so it is not exact", "use --arithmetic interval (certified) or double");
  if (opts.prune_mass > 0) throw InputError("", "--prune-mass", "bounds mode does not prune", "drop --prune-mass");
  clear_interrupt();
  BoundsOptions b;
  b.horizon = opts.horizon;
  b.certified = opts.arithmetic == Arithmetic::Interval;
  b.log2 = opts.log2;
  b.threads = opts.threads;
  b.max_beliefs = opts.max_work;
  b.max_seconds = opts.max_seconds;
  b.merge_bits = opts.merge_bits;
  b.progress = opts.progress;
  b.gradient = opts.gradient;
  BoundsResult r = bounds_policy_entropy(m, p, b);
  EngineResult res;
  res.arithmetic = arithmetic_name(opts.arithmetic);
  res.log_base = opts.log2 ? "2" : "e";
  res.mode = "bounds";
  res.horizon = opts.horizon;
  res.precision_bits = 53;
  WorkEstimate w = estimate_work(m, p, opts.horizon);
  if (w.exact) res.sequences = count_str(static_cast<Count>(w.sequences_per_depth.back()));
  for (auto c : r.nodes_per_step) res.classes += c;
  res.entropy = b.certified ? enclosure_of_bounds(r.lower, r.upper) : enclosure_of(r.lower);
  for (std::size_t i = 0; i < r.gradient_lower.size(); ++i)
    res.gradient.push_back(b.certified ? enclosure_of_bounds(r.gradient_lower[i], r.gradient_upper[i])
                                       : enclosure_of(r.gradient_lower[i]));
  res.seconds = r.seconds;
  return res;
}
}  // namespace

EngineResult evaluate(const Model& m, const Policy& p, const EngineOptions& opts) {
  if (opts.horizon < 0) throw InputError("", "--horizon", "horizon must be >= 0");
  if (opts.horizon > kMaxHorizon)
    throw WorkRefused("horizon " + std::to_string(opts.horizon) + " is over the limit of " + std::to_string(kMaxHorizon));
  if (!(opts.max_work > 0) || !(opts.max_seconds > 0) || !(opts.max_memory >= 0) || std::isinf(opts.max_work) ||
      std::isinf(opts.max_seconds) || std::isinf(opts.max_memory))
    throw InputError("", "--max-work", "the work, time and memory budgets must be finite and positive");
  if (p.n_obs != m.n_obs() || p.n_actions != m.n_actions())
    throw InputError("", "", "policy was read for a different model");
  if (!(opts.prune_mass >= 0) || !std::isfinite(opts.prune_mass) || opts.prune_mass >= 1)
    throw InputError("", "--prune-mass", "must be in [0, 1)", "use e.g. 1e-10");
  if (opts.prune_mass > 0) {
    if (opts.arithmetic == Arithmetic::Exact)
      throw InputError("", "--prune-mass", "pruning leaves out probability, so the result is not exact",
                       "use --arithmetic interval (certified enclosures widened by the bound)");
    if (opts.hessian)
      throw InputError("", "--prune-mass", "has no bound for the Hessian", "drop --hessian or --prune-mass");
    if (opts.mode == Mode::Tree) throw InputError("", "--prune-mass", "needs merged mode", "use --mode merged (or auto)");
  }
  if (opts.hessian) {
    // Up to ten accumulators of D^2 entries each (an MPFI and a rational part, ~200 bytes).
    const double D = p.n_params(), budget = opts.max_memory > 0 ? opts.max_memory : default_max_memory();
    const double need = 10.0 * D * D * 200.0;
    if (need > budget)
      throw WorkRefused("the Hessian over " + std::to_string(p.n_params()) + " logits needs about " +
                        std::to_string(static_cast<long long>(need / 1048576)) + " MiB, over the memory budget of " +
                        std::to_string(static_cast<long long>(budget / 1048576)) +
                        " MiB; drop --hessian, use a smaller memory K, or raise --max-memory");
  }
  if (opts.merge_bits < 1 || opts.merge_bits > 52)
    throw InputError("", "--merge-bits", "must be in [1, 52]", "use the default 40, or e.g. 16 for a faster, wider enclosure");
  if (opts.mode != Mode::Bounds && opts.merge_bits != EngineOptions{}.merge_bits)
    throw InputError("", "--merge-bits", "only bounds mode merges beliefs on a grid", "add --mode bounds, or drop --merge-bits");
  if (opts.mode == Mode::Bounds) return evaluate_bounds(m, p, opts);
  double tree_nodes = 0;
  EngineOptions run = opts;
  WorkEstimate w;
  if (opts.prune_mass > 0) run.mode = Mode::Merged;
  if (run.mode != Mode::Merged) {
    w = estimate_work(m, p, opts.horizon);
    tree_nodes = static_cast<double>(w.tree_nodes);
    if (opts.mode == Mode::Auto) {
      ModePlan plan = plan_with(m, p, opts, w);
      if (!plan.fits)
        throw WorkRefused(plan_refusal(plan, opts.hessian ? "drop --hessian and use --mode bounds (H and the gradient)"
                                             : opts.arithmetic == Arithmetic::Exact
                                                 ? "--mode bounds --arithmetic interval computes H and the gradient (certified)"
                                                 : "--mode bounds computes H and the gradient"));
      run.mode = plan.mode;
    }
  }
  if (run.mode == Mode::Tree) {
    if (static_cast<double>(w.tree_nodes) > opts.max_work) {
      int fits = -1;
      long double cum = 0;
      for (std::size_t d = 0; d + 1 < w.sequences_per_depth.size(); ++d) {
        cum += w.sequences_per_depth[d];
        if (static_cast<double>(cum) <= opts.max_work) fits = static_cast<int>(d);
      }
      std::ostringstream msg;
      auto big = [](long double x) {
        std::ostringstream s;
        if (!(x < 1e300L))
          s << "more than 1e300";
        else
          s << static_cast<double>(x);
        return s.str();
      };
      msg << "tree mode at horizon " << opts.horizon << " needs " << big(w.tree_nodes) << " node expansions ("
          << big(w.sequences_per_depth.back()) << " sequences), over --max-work "
          << opts.max_work << "; " << (fits >= 0 ? "horizon " + std::to_string(fits) + " fits, " : "")
          << "or use --mode merged, or raise --max-work";
      throw WorkRefused(msg.str());
    }
  }
  clear_interrupt();
  switch (opts.arithmetic) {
    case Arithmetic::Exact: {
      set_mpfi_precision(run.precision_bits);
      return Engine<ExactArith, Rational>(m, p, run, tree_nodes).run();
    }
    case Arithmetic::Interval: {
      set_mpfi_precision(std::max(opts.precision_bits, 128));
      if (opts.precision_bits <= 53) return Engine<IntervalArith, DInterval>(m, p, run, tree_nodes).run();
      set_mpfi_precision(opts.precision_bits);
      return Engine<MpfiArith, Mpfi>(m, p, run, tree_nodes).run();
    }
    case Arithmetic::Double:
      set_mpfi_precision(128);
      return Engine<DoubleArith, double>(m, p, run, tree_nodes).run();
  }
  throw std::logic_error("unknown arithmetic");
}

Rational sequence_probability(const Model& m, const std::vector<int>& actions, const std::vector<int>& observations,
                              int s0) {
  if (actions.size() != observations.size() || actions.empty())
    throw InputError("", "", "a sequence needs as many actions as observations, at least one");
  const int N = m.n_states();
  std::vector<Rational> alpha(N);
  if (s0 >= 0)
    alpha[s0] = 1;
  else
    alpha = m.initial;
  for (std::size_t t = 0; t < actions.size(); ++t) {
    std::vector<Rational> next(N);
    for (int j = 0; j < N; ++j) {
      if (alpha[j] == 0) continue;
      Rational w = alpha[j] * m.emission[j][actions[t]][observations[t]];
      if (w == 0) continue;
      for (int i = 0; i < N; ++i) next[i] += w * m.transition[j][i];
    }
    alpha.swap(next);
  }
  Rational sum = 0;
  for (const auto& x : alpha) sum += x;
  return sum;
}

std::vector<PosteriorRow> posterior_table(const Model& m, const Policy& p, int horizon, std::size_t limit) {
  if (!p.has_rational_probabilities())
    throw InputError(p.file, "/parameterization", "the exact posterior table needs rational policy probabilities",
                     "give the policy as probabilities, or drop --posterior");
  auto pi = p.rational_probabilities();
  const int N = m.n_states(), S = static_cast<int>(m.initial_support.size());
  std::vector<PosteriorRow> rows;
  // Depth-first over (a_t, o_t); alpha[k][s] = P(s0_k, o_{0:t-1}, s_t | a_{0:t-1}), w = policy weight.
  std::function<void(int, int, const std::vector<Rational>&, const Rational&, PosteriorRow&)> go =
      [&](int t, int q, const std::vector<Rational>& alpha, const Rational& w, PosteriorRow& path) {
        for (int a = 0; a < m.n_actions(); ++a) {
          if (pi[q][a] == 0) continue;
          for (int o = 0; o < m.n_obs(); ++o) {
            std::vector<Rational> next(alpha.size());
            std::vector<Rational> f(S);
            bool any = false;
            for (int k = 0; k < S; ++k)
              for (int j = 0; j < N; ++j) {
                Rational x = alpha[k * N + j] * m.emission[j][a][o];
                if (x == 0) continue;
                any = true;
                f[k] += x;
                for (int i = 0; i < N; ++i) next[k * N + i] += x * m.transition[j][i];
              }
            if (!any) continue;
            path.actions.push_back(a);
            path.observations.push_back(o);
            Rational w2 = w * pi[q][a];
            if (t == horizon) {
              if (rows.size() >= limit)
                throw WorkRefused("the posterior table has more than " + std::to_string(limit) +
                                  " rows; lower the horizon or raise --max-rows");
              PosteriorRow r = path;
              Rational fy = 0;
              for (const auto& x : f) fy += x;
              r.probability = w2 * fy;
              for (const auto& x : f) r.posterior.push_back(x / fy);
              rows.push_back(std::move(r));
            } else {
              go(t + 1, p.next[q][o], next, w2, path);
            }
            path.actions.pop_back();
            path.observations.pop_back();
          }
        }
      };
  std::vector<Rational> alpha(static_cast<std::size_t>(S) * N);
  for (int k = 0; k < S; ++k) alpha[k * N + m.initial_support[k]] = m.initial[m.initial_support[k]];
  PosteriorRow path;
  go(0, 0, alpha, Rational(1), path);
  return rows;
}

}  // namespace apx

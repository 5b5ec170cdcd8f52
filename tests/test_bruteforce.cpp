// An independent brute-force reference for H(S0 | Y_{0:T}), its gradient and Hessian in the
// softmax logits, and the sequence count. It uses neither observable operators nor any code
// of src/engine/: it enumerates every tuple (s_{0:T}, a_{0:T}, o_{0:T}), multiplies
//   P(s0, s_{1:T}, o, a) = mu0(s0) * prod_t pi(a_t | q_t) E(o_t | s_t, a_t) * prod_{t<T} P(s_{t+1} | s_t)
// (q_t: the memory state, q_0 = 0, q_{t+1} = Policy::next[q_t][o_t]), and sums over the state
// paths to get P(s0, y), y = (o, a). Probability policies are handled in exact rationals,
// logits policies in 100-digit MPFR floating point; logarithms always in 100-digit MPFR.
//
// Derivatives (derived here, independently). For theta_i = theta_{q,a}:
//   d pi(b|q') / d theta_{q,a} = [q'=q] pi(b|q') ([a=b] - pi(a|q)).
// Product rule over the policy factors of one path (the model factors do not depend on theta):
//   dP_path / d theta_i = P_path * c_i(y),   c_i(y) = N_{q,a}(y) - n_q(y) pi(a|q),
// where n_q(y) = #{t : q_t = q} and N_{q,a}(y) = #{t : q_t = q, a_t = a}. A factor with
// pi(b|q) = 0 has all its derivatives 0 as well (they carry the factor pi(b|q)), consistent
// with P_path = 0 there. Differentiating c_i once more:
//   d c_i / d theta_j = dc_ij = -n_q(y) [q_j = q] pi(a|q) ([a=a_j] - pi(a_j|q)),
//   d^2 P_path / d theta_i d theta_j = P_path (c_i c_j + dc_ij).
// As c(y) is the same on every path of y, the same holds for P = P(s0,y) and P_y = P(y).
// With f = P ln(P / P_y) (H = -sum f / ln 2):
//   f_i  = P_i ln(P/P_y) + [P_i - P P_{y,i} / P_y]
//   f_ij = P_ij ln(P/P_y) + [P_i P_j / P + P_ij - P_i P_{y,j}/P_y - P_j P_{y,i}/P_y
//                            - P P_{y,ij}/P_y + P P_{y,i} P_{y,j} / P_y^2]
// The bracketed terms (from differentiating the posterior P/P_y) are computed too; summed
// over s0 they reduce to c_i (sum P - P_y sum P / P_y) and c_i c_j (sum P - P_y), which are
// evaluated (exactly, for rationals) rather than assumed to vanish.
//
// A second test checks this derivation itself against high-precision central finite
// differences of the reference's own H (and gradient) in the logits.

#include <catch2/catch.hpp>

#include <boost/multiprecision/mpfr.hpp>
#include <chrono>
#include <cstdint>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "apx/engine/engine.hpp"
#include "apx/common/json_input.hpp"
#include "apx/model/model.hpp"
#include "apx/model/policy.hpp"
#include "apx/claims/random_model.hpp"
#include "apx/numbers/rational.hpp"
#include "helpers.hpp"

namespace {

namespace bmp = boost::multiprecision;
using Big = bmp::number<bmp::mpfr_float_backend<100>, bmp::et_off>;
using apx::Rational;

Big to_big(const Rational& r) {
  Big x;
  mpfr_set_q(x.backend().data(), r.backend().data(), MPFR_RNDN);
  return x;
}
Big to_big(const Big& x) { return x; }

template <class Num>
Num from_rational(const Rational& r);
template <>
Rational from_rational<Rational>(const Rational& r) { return r; }
template <>
Big from_rational<Big>(const Rational& r) { return to_big(r); }

Big parse_big(const std::string& s) {
  Big x;
  REQUIRE(mpfr_set_str(x.backend().data(), s.c_str(), 10, MPFR_RNDN) == 0);
  return x;
}

std::string show(const Big& x) { return x.str(40, std::ios_base::scientific); }

struct Reference {
  Big entropy;
  std::vector<Big> gradient;  // index q * nA + a
  std::vector<Big> hessian;   // row-major D x D
  long long sequences = 0;
};

template <class Num>
struct BruteForce {
  const apx::Model& m;
  const apx::Policy& p;
  const std::vector<std::vector<Num>>& pi;  // pi[q][a]
  int T;
  int S, O, A;
  std::vector<Num> mu0;
  std::vector<std::vector<std::vector<Num>>> trans;  // [a][s][s']: P(s' | s, a) (the same for every a in the paper's class)
  std::vector<std::vector<std::vector<Num>>> emis;
  std::vector<Num> joint;  // [y * S + s0] = P(s0, y)

  BruteForce(const apx::Model& m_, const apx::Policy& p_, const std::vector<std::vector<Num>>& pi_, int T_)
      : m(m_), p(p_), pi(pi_), T(T_), S(m_.n_states()), O(m_.n_obs()), A(m_.n_actions()) {
    for (int s = 0; s < S; ++s) mu0.push_back(from_rational<Num>(m.initial[s]));
    trans.assign(A, std::vector<std::vector<Num>>(S, std::vector<Num>(S)));
    emis.assign(S, std::vector<std::vector<Num>>(A, std::vector<Num>(O)));
    for (int a = 0; a < A; ++a)
      for (int s = 0; s < S; ++s)
        for (int s2 = 0; s2 < S; ++s2) trans[a][s][s2] = from_rational<Num>(m.transition_of(a)[s][s2]);
    for (int s = 0; s < S; ++s)
      for (int a = 0; a < A; ++a)
        for (int o = 0; o < O; ++o) emis[s][a][o] = from_rational<Num>(m.emission[s][a][o]);
  }

  // Every (s_t, a_t, o_t) for t = 0..T; y is encoded in mixed radix, digit t = o_t * A + a_t.
  // s_t ~ P(. | s_{t-1}, a_{t-1}): the previous step's action moves the state.
  void rec(int t, int s_prev, int a_prev, int s0, int q, const Num& prod, long long y, long long stride) {
    for (int s = 0; s < S; ++s) {
      const Num& f = t == 0 ? mu0[s] : trans[a_prev][s_prev][s];
      if (f == 0) continue;
      Num p1 = prod * f;
      int first = t == 0 ? s : s0;
      for (int a = 0; a < A; ++a) {
        if (pi[q][a] == 0) continue;
        Num p2 = p1 * pi[q][a];
        for (int o = 0; o < O; ++o) {
          if (emis[s][a][o] == 0) continue;
          Num p3 = p2 * emis[s][a][o];
          long long y2 = y + stride * (o * A + a);
          if (t == T)
            joint[y2 * S + first] += p3;
          else
            rec(t + 1, s, a, first, p.next[q][o], p3, y2, stride * O * A);
        }
      }
    }
  }

  Reference run(bool derivatives, bool log2 = true) {
    long long Y = 1;
    for (int t = 0; t <= T; ++t) Y *= O * A;
    joint.assign(static_cast<std::size_t>(Y * S), Num(0));
    rec(0, -1, -1, -1, 0, Num(1), 0, 1);

    const int M = p.n_memory();
    const int D = M * A;
    Reference r;
    r.entropy = 0;
    r.gradient.assign(D, Big(0));
    r.hessian.assign(static_cast<std::size_t>(D) * D, Big(0));
    std::vector<Big> acc_q(M, Big(0));  // sum_y n_q(y) sum_s0 P ln(P/P_y)

    std::vector<int> oseq(T + 1), aseq(T + 1);
    std::vector<int> n(M);
    std::vector<std::vector<int>> N(M, std::vector<int>(A));
    std::vector<Num> c(D);
    std::vector<Big> cb(D);
    std::vector<int> active;
    for (long long y = 0; y < Y; ++y) {
      Num Py(0);
      for (int s0 = 0; s0 < S; ++s0) Py += joint[y * S + s0];
      if (Py == 0) continue;
      ++r.sequences;
      // L = sum_{s0: P > 0} P ln(P / P_y)
      Big L = 0;
      Num sumP(0);
      for (int s0 = 0; s0 < S; ++s0) {
        const Num& P = joint[y * S + s0];
        if (P == 0) continue;
        sumP += P;
        L += to_big(P) * log(to_big(Num(P / Py)));
      }
      r.entropy -= L;
      if (!derivatives) continue;

      long long rest = y;
      for (int t = 0; t <= T; ++t) {
        int d = static_cast<int>(rest % (O * A));
        rest /= O * A;
        oseq[t] = d / A;
        aseq[t] = d % A;
      }
      std::fill(n.begin(), n.end(), 0);
      for (auto& row : N) std::fill(row.begin(), row.end(), 0);
      int q = 0;
      for (int t = 0; t <= T; ++t) {
        ++n[q];
        ++N[q][aseq[t]];
        q = p.next[q][oseq[t]];
      }
      active.clear();
      for (int qq = 0; qq < M; ++qq) {
        if (n[qq] == 0) continue;
        for (int a = 0; a < A; ++a) {
          int i = qq * A + a;
          c[i] = Num(N[qq][a]) - Num(n[qq]) * pi[qq][a];
          cb[i] = to_big(c[i]);
          active.push_back(i);
        }
        acc_q[qq] += Big(n[qq]) * L;
      }
      // Posterior-derivative terms, summed over s0 (see the header comment).
      Num kappa1 = sumP - Py * sumP / Py;
      Num kappa2 = sumP - Py;
      for (int i : active) {
        Big v = cb[i] * L;
        r.gradient[i] -= v;
        if (kappa1 != 0) r.gradient[i] -= to_big(Num(c[i] * kappa1));
        for (int j : active) {
          r.hessian[static_cast<std::size_t>(i) * D + j] -= v * cb[j];
          if (kappa2 != 0) r.hessian[static_cast<std::size_t>(i) * D + j] -= to_big(Num(c[i] * c[j] * kappa2));
        }
      }
    }
    // - sum_y dc_ij L_y, with dc_ij = -n_q pi_a ([a=a'] - pi_a') inside one memory row.
    if (derivatives)
      for (int q = 0; q < M; ++q)
        for (int a = 0; a < A; ++a)
          for (int a2 = 0; a2 < A; ++a2) {
            Big pa = to_big(pi[q][a]), pa2 = to_big(pi[q][a2]);
            r.hessian[static_cast<std::size_t>(q * A + a) * D + q * A + a2] +=
                acc_q[q] * pa * (Big(a == a2 ? 1 : 0) - pa2);
          }
    if (log2) {
      Big ln2 = log(Big(2));
      r.entropy /= ln2;
      for (auto& g : r.gradient) g /= ln2;
      for (auto& h : r.hessian) h /= ln2;
    }
    return r;
  }
};

Reference reference_rational(const apx::Model& m, const apx::Policy& p, int T, bool derivatives = true) {
  REQUIRE(p.param == apx::Parameterization::Probabilities);
  BruteForce<Rational> bf(m, p, p.values, T);
  return bf.run(derivatives);
}

std::vector<std::vector<Big>> softmax(const std::vector<std::vector<Big>>& theta) {
  std::vector<std::vector<Big>> pi = theta;
  for (auto& row : pi) {
    Big z = 0;
    for (auto& x : row) {
      x = exp(x);
      z += x;
    }
    for (auto& x : row) x /= z;
  }
  return pi;
}

Reference reference_big(const apx::Model& m, const apx::Policy& p, const std::vector<std::vector<Big>>& pi, int T,
                        bool derivatives = true) {
  BruteForce<Big> bf(m, p, pi, T);
  return bf.run(derivatives);
}

std::vector<std::vector<Big>> logits_of(const apx::Policy& p) {
  std::vector<std::vector<Big>> theta;
  for (auto& row : p.values) {
    theta.emplace_back();
    for (auto& x : row) theta.back().push_back(to_big(x));
  }
  return theta;
}

struct Case {
  std::uint64_t seed;
  int S, O, A, K, T;
};

std::string describe(const Case& c) {
  std::ostringstream os;
  os << "seed=" << c.seed << " states=" << c.S << " obs=" << c.O << " actions=" << c.A << " K=" << c.K
     << " T=" << c.T;
  return os.str();
}

// Every combination of states 2..3, observations 2..3, actions 1..3, K 0..2, T 0..3, each with
// its own seeds. The engine's cost grows like (tuples) x D^2 (D = number of logits, for the
// Hessian): small combinations (cost < 1e6) get `per_combo` seeds, larger ones one, and those
// above `max_cost` none (the largest, states=obs=actions=3 with K=2 and T=3, costs 8e8; every
// other combination is below 2e8).
std::vector<Case> cases(std::uint64_t base, int per_combo, double max_cost) {
  std::vector<Case> out;
  std::uint64_t seed = base;
  for (int T = 0; T <= 3; ++T)
    for (int K = 0; K <= 2; ++K)
      for (int S = 2; S <= 3; ++S)
        for (int O = 2; O <= 3; ++O)
          for (int A = 1; A <= 3; ++A) {
            double tuples = 1, memory = 0, pow = 1;
            for (int t = 0; t <= T; ++t) tuples *= S * O * A;
            for (int l = 0; l <= K; ++l, pow *= O) memory += pow;
            double cost = tuples * (memory * A) * (memory * A);
            int reps = cost < 1e6 ? per_combo : 1;
            if (cost > max_cost) continue;
            for (int r = 0; r < reps; ++r) out.push_back({seed++, S, O, A, K, T});
          }
  return out;
}

// The references are computed in 100-digit MPFR (unit roundoff 1e-100) over at most ~1e8
// operations on values below 1e3, so their error is below ~1e-89; the engine's enclosure must
// contain the reference up to this, and no more: every enclosure is compared at its own width.
const Big kReferenceError("1e-70");

double g_engine_seconds = 0;  // time spent in apx::evaluate
Big g_max_width = 0;          // widest engine enclosure seen

struct Checker {
  std::string where;
  Big slack;
  long long checked = 0, failed = 0;
  void check(const std::string& entry, const Big& ref, const apx::Enclosure& e) {
    ++checked;
    Big lo = parse_big(e.lower), hi = parse_big(e.upper);
    bool ok = lo - slack <= ref && ref <= hi + slack;
    if (hi - lo > g_max_width) g_max_width = hi - lo;
    if (!ok) {
      ++failed;
      FAIL_CHECK(where << " " << entry << ": reference " << show(ref) << " not in engine [" << e.lower << ", "
                       << e.upper << "]");
    }
  }
};

void compare_one(const Case& c, const apx::Model& m, const apx::Policy& p, const Reference& ref, apx::Mode mode,
                 apx::Arithmetic arith, apx::Derivatives derivatives, const Big& slack, long long& total_checked) {
  apx::EngineOptions opts;
  opts.horizon = c.T;
  opts.arithmetic = arith;
  opts.mode = mode;
  opts.threads = 1;
  opts.precision_bits = 128;
  opts.gradient = true;
  opts.hessian = true;
  opts.derivatives = derivatives;
  std::string where = describe(c) + (mode == apx::Mode::Tree ? " mode=tree" : " mode=merged") + " arithmetic=" +
                      apx::arithmetic_name(arith) +
                      (derivatives == apx::Derivatives::Jets ? " derivatives=jets" : " derivatives=score");
  apx::EngineResult res;
  auto te = std::chrono::steady_clock::now();
  try {
    res = apx::evaluate(m, p, opts);
    g_engine_seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - te).count();
  } catch (const std::exception& e) {
    FAIL_CHECK(where << ": engine threw: " << e.what());
    return;
  }
  const int D = p.n_params();
  if (res.sequences != std::to_string(ref.sequences))
    FAIL_CHECK(where << " sequences: engine " << res.sequences << ", reference " << ref.sequences);
  if (static_cast<int>(res.gradient.size()) != D || static_cast<long long>(res.hessian.size()) != 1LL * D * D) {
    FAIL_CHECK(where << ": engine gradient/hessian size " << res.gradient.size() << "/" << res.hessian.size()
                     << ", expected " << D << "/" << D * D);
    return;
  }
  Checker ck{where, slack};
  ck.check("entropy", ref.entropy, res.entropy);
  for (int q = 0; q < p.n_memory(); ++q)
    for (int a = 0; a < m.n_actions(); ++a) {
      std::string key = "q=" + p.history_label(q, m) + " a=" + m.actions[a];
      ck.check("gradient[" + key + "]", ref.gradient[p.param_index(q, a)], res.gradient[p.param_index(q, a)]);
    }
  for (int i = 0; i < D; ++i)
    for (int j = 0; j < D; ++j) {
      std::string key = "hessian[(q=" + p.history_label(i / m.n_actions(), m) + ",a=" + m.actions[i % m.n_actions()] +
                        "),(q=" + p.history_label(j / m.n_actions(), m) + ",a=" + m.actions[j % m.n_actions()] + ")]";
      ck.check(key, ref.hessian[static_cast<std::size_t>(i) * D + j], res.hessian[static_cast<std::size_t>(i) * D + j]);
    }
  total_checked += ck.checked;
}

apx::RandomModelSpec spec_of(const Case& c, bool action_dependent = false) {
  apx::RandomModelSpec spec;
  spec.action_dependent = action_dependent;
  spec.states = c.S;
  spec.observations = c.O;
  spec.actions = c.A;
  spec.zero_fraction = 0.3;
  return spec;
}

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace

// Both ways of computing the derivatives (engine.hpp's Derivatives) against the reference.
void compare(const Case& c, const apx::Model& m, const apx::Policy& p, const Reference& ref, apx::Mode mode,
             apx::Arithmetic arith, const Big& slack, long long& total_checked) {
  for (apx::Derivatives d : {apx::Derivatives::Jets, apx::Derivatives::Score})
    compare_one(c, m, p, ref, mode, arith, d, slack, total_checked);
}

TEST_CASE("brute force: exact engine matches an independent enumeration (probability policies)", "[bruteforce]") {
  auto t0 = std::chrono::steady_clock::now();
  g_engine_seconds = 0;
  g_max_width = 0;
  const Big slack = kReferenceError;
  long long checked = 0;
  auto cs = apx::test::scaled(cases(1, 2, 1e9));
  for (const Case& c : cs) {
    apx::Model m = apx::random_model(c.seed, spec_of(c));
    apx::Policy p = apx::random_policy(c.seed, m, c.K, false);
    Reference ref = reference_rational(m, p, c.T);
    compare(c, m, p, ref, apx::Mode::Tree, apx::Arithmetic::Exact, slack, checked);
    compare(c, m, p, ref, apx::Mode::Merged, apx::Arithmetic::Exact, slack, checked);
  }
  WARN("bruteforce exact: " << cs.size() << " models, " << checked << " enclosures checked in " << seconds_since(t0)
                            << " s (engine " << g_engine_seconds << " s), widest enclosure " << show(g_max_width));
  CHECK(checked > 0);
}

TEST_CASE("brute force: interval engine matches an independent enumeration (logits policies)", "[bruteforce]") {
  auto t0 = std::chrono::steady_clock::now();
  g_engine_seconds = 0;
  g_max_width = 0;
  const Big slack = kReferenceError;
  long long checked = 0;
  auto cs = apx::test::scaled(cases(100001, 1, 2e8));
  for (const Case& c : cs) {
    apx::Model m = apx::random_model(c.seed, spec_of(c));
    apx::Policy p = apx::random_policy(c.seed, m, c.K, true);
    Reference ref = reference_big(m, p, softmax(logits_of(p)), c.T);
    compare(c, m, p, ref, apx::Mode::Tree, apx::Arithmetic::Interval, slack, checked);
    compare(c, m, p, ref, apx::Mode::Merged, apx::Arithmetic::Interval, slack, checked);
  }
  WARN("bruteforce interval: " << cs.size() << " models, " << checked << " enclosures checked in "
                               << seconds_since(t0) << " s (engine " << g_engine_seconds << " s), widest enclosure " << show(g_max_width));
  CHECK(checked > 0);
}

TEST_CASE("brute force: general POMDPs (transitions that depend on the action), every mode and arithmetic", "[bruteforce]") {
  // The same enumeration over state paths, with s_{t+1} ~ P(. | s_t, a_t): exact (probability
  // policies) and 128-bit MPFI (logits) in tree and merged mode, both derivative paths; bounds
  // mode (certified, wider) and double intervals must contain the reference too.
  auto t0 = std::chrono::steady_clock::now();
  long long checked = 0;
  int general = 0;
  for (const Case& c : apx::test::scaled(cases(300001, 1, 2e7))) {
    if (c.A < 2) continue;
    apx::Model m = apx::random_model(c.seed, spec_of(c, true));
    general += m.action_dependent();
    const bool logits = c.seed % 2 == 0;
    apx::Policy p = apx::random_policy(c.seed, m, c.K, logits);
    Reference ref = logits ? reference_big(m, p, softmax(logits_of(p)), c.T) : reference_rational(m, p, c.T);
    const apx::Arithmetic ar = logits ? apx::Arithmetic::Interval : apx::Arithmetic::Exact;
    compare(c, m, p, ref, apx::Mode::Tree, ar, kReferenceError, checked);
    compare(c, m, p, ref, apx::Mode::Merged, ar, kReferenceError, checked);
    // bounds mode and double intervals: certified in doubles, compared at their own widths
    // (with the reference's own error as the only slack); the Hessian too
    for (apx::Mode mode : {apx::Mode::Bounds, apx::Mode::Tree}) {
      apx::EngineOptions o;
      o.horizon = c.T;
      o.arithmetic = apx::Arithmetic::Interval;
      o.mode = mode;
      o.precision_bits = 53;
      o.hessian = true;
      const apx::EngineResult r = apx::evaluate(m, p, o);
      Checker ck{describe(c) + (mode == apx::Mode::Bounds ? " mode=bounds" : " mode=tree double intervals"), kReferenceError};
      ck.check("entropy", ref.entropy, r.entropy);
      for (std::size_t i = 0; i < r.gradient.size(); ++i) ck.check("gradient " + std::to_string(i), ref.gradient[i], r.gradient[i]);
      for (std::size_t i = 0; i < r.hessian.size(); ++i) ck.check("hessian " + std::to_string(i), ref.hessian[i], r.hessian[i]);
      checked += ck.checked;
    }
  }
  WARN("bruteforce general POMDPs: " << general << " action-dependent models, " << checked << " enclosures checked in "
                                     << seconds_since(t0) << " s");
  CHECK(general >= apx::test::scaled(40));
}

TEST_CASE("brute force: the reference's derivatives match high-precision finite differences", "[bruteforce]") {
  // Central differences of the reference's own H (for the gradient) and gradient (for the
  // Hessian), at 100 digits with step 1e-30: truncation ~1e-60, rounding ~1e-70.
  const Big h("1e-30"), tol("1e-45");
  const std::vector<Case> cs = {{7, 2, 2, 2, 0, 2}, {8, 3, 2, 2, 1, 2}, {9, 2, 3, 3, 1, 1},
                                {10, 3, 3, 2, 2, 2}, {11, 2, 2, 3, 2, 3}, {12, 3, 2, 1, 1, 2}};
  for (const Case& c : cs) {
    apx::Model m = apx::random_model(c.seed, spec_of(c));
    apx::Policy p = apx::random_policy(c.seed, m, c.K, true);
    auto theta = logits_of(p);
    Reference ref = reference_big(m, p, softmax(theta), c.T);
    const int D = p.n_params(), A = m.n_actions();
    for (int i = 0; i < D; ++i) {
      auto plus = theta, minus = theta;
      plus[i / A][i % A] += h;
      minus[i / A][i % A] -= h;
      Reference rp = reference_big(m, p, softmax(plus), c.T);
      Reference rm = reference_big(m, p, softmax(minus), c.T);
      Big fd = (rp.entropy - rm.entropy) / (2 * h);
      if (abs(fd - ref.gradient[i]) > tol)
        FAIL_CHECK(describe(c) << " gradient[" << i << "]: analytic " << show(ref.gradient[i]) << ", finite difference "
                               << show(fd));
      for (int j = 0; j < D; ++j) {
        Big fdh = (rp.gradient[j] - rm.gradient[j]) / (2 * h);
        Big an = ref.hessian[static_cast<std::size_t>(j) * D + i];
        if (abs(fdh - an) > tol)
          FAIL_CHECK(describe(c) << " hessian[" << j << "][" << i << "]: analytic " << show(an)
                                 << ", finite difference " << show(fdh));
      }
    }
    // The rational and the floating-point instantiations agree on a probability policy.
    apx::Policy pp = apx::random_policy(c.seed, m, c.K, false);
    Reference rr = reference_rational(m, pp, c.T);
    std::vector<std::vector<Big>> pib;
    for (auto& row : pp.values) {
      pib.emplace_back();
      for (auto& x : row) pib.back().push_back(to_big(x));
    }
    Reference rb = reference_big(m, pp, pib, c.T);
    CHECK(rr.sequences == rb.sequences);
    if (abs(rr.entropy - rb.entropy) > tol) FAIL_CHECK(describe(c) << " rational vs float entropy differ");
    for (int i = 0; i < D; ++i)
      if (abs(rr.gradient[i] - rb.gradient[i]) > tol) FAIL_CHECK(describe(c) << " rational vs float gradient " << i);
    for (int i = 0; i < D * D; ++i)
      if (abs(rr.hessian[i] - rb.hessian[i]) > tol) FAIL_CHECK(describe(c) << " rational vs float hessian " << i);
  }
}

TEST_CASE("brute force: hand-checked tiny model", "[bruteforce]") {
  // One state: S0 is known, H = 0 and every derivative is 0. Two states that one action
  // reveals and the other does not, with pi = (1/2, 1/2), T = 0, mu0 uniform:
  // H = P(a = blind) * 1 bit = 1/2.
  apx::RandomModelSpec spec;
  spec.states = 2;
  spec.observations = 2;
  spec.actions = 2;
  apx::Model m = apx::random_model(1, spec);
  m.initial = {Rational(1, 2), Rational(1, 2)};
  m.initial_support = {0, 1};
  m.transition = {{Rational(1), Rational(0)}, {Rational(0), Rational(1)}};
  // action 0 reveals the state, action 1 always shows observation 0
  m.emission = {{{Rational(1), Rational(0)}, {Rational(1), Rational(0)}},
                {{Rational(0), Rational(1)}, {Rational(1), Rational(0)}}};
  apx::Policy p = apx::random_policy(1, m, 0, false);
  p.values = {{Rational(1, 2), Rational(1, 2)}};
  Reference r = reference_rational(m, p, 0);
  CHECK(r.sequences == 3);
  CHECK(abs(r.entropy - Big("0.5")) < Big("1e-90"));
  // H(theta) = pi_1 = e^{t1} / (e^{t0} + e^{t1}): dH/dt1 = pi_0 pi_1 = 1/4, dH/dt0 = -1/4,
  // d2H/dt1^2 = pi_0 pi_1 (pi_0 - pi_1) = 0 at the uniform point.
  CHECK(abs(r.gradient[0] + Big("0.25")) < Big("1e-90"));
  CHECK(abs(r.gradient[1] - Big("0.25")) < Big("1e-90"));
  for (auto& x : r.hessian) CHECK(abs(x) < Big("1e-90"));
}

TEST_CASE("the engine encloses models/reference-values.json (an independent 80-digit brute force)", "[bruteforce]") {
  // Each entry: H(S0 | Y_{0:T}) and its gradient in the logits for T = 0..4, error < 1e-38 as the
  // file states, and the number of sequences with P(y) > 0. The engine runs in exact arithmetic
  // for the probabilities policy and in certified intervals for the logits policy.
  const std::string dir = std::string(APX_SOURCE_DIR) + "/models/";
  const nlohmann::json refs = apx::read_json_file(dir + "reference-values.json");
  const Big error("1e-38");
  int entries = 0;
  long long checked = 0;
  for (const auto& entry : refs.at("entries")) {
    apx::Model m = apx::load_model(dir + entry.at("model").get<std::string>());
    apx::Policy p = apx::load_policy(dir + entry.at("policy").get<std::string>(), m);
    for (const auto& [T, value] : entry.at("values_bits").items()) {
      apx::EngineOptions o;
      o.horizon = std::stoi(T);
      o.arithmetic = p.has_rational_probabilities() ? apx::Arithmetic::Exact : apx::Arithmetic::Interval;
      o.precision_bits = 160;
      o.threads = 1;
      apx::EngineResult r = apx::evaluate(m, p, o);
      const std::string where = entry.at("policy").get<std::string>() + " T=" + T;
      INFO(where);
      auto inside = [&](const Big& ref, const apx::Enclosure& e) {
        ++checked;
        return parse_big(e.lower) - error <= ref && ref <= parse_big(e.upper) + error;
      };
      CHECK(inside(parse_big(value.get<std::string>()), r.entropy));
      const auto& count = entry.at("sequences").at(T);
      REQUIRE(apx::is_json_number(count));
      CHECK(r.sequences == apx::literal_text(count));
      const auto& grads = entry.at("gradient_bits").at(T);
      REQUIRE(static_cast<int>(grads.size()) == p.n_params());
      for (const auto& g : grads) {
        std::string label = "[";
        for (std::size_t i = 0; i < g.at("history").size(); ++i) label += (i ? "," : "") + g.at("history")[i].get<std::string>();
        label += "]";
        int q = -1, a = -1;
        for (int k = 0; k < p.n_memory(); ++k)
          if (p.history_label(k, m) == label) q = k;
        for (int k = 0; k < m.n_actions(); ++k)
          if (m.actions[k] == g.at("action").get<std::string>()) a = k;
        REQUIRE(q >= 0);
        REQUIRE(a >= 0);
        INFO("gradient " << label << " " << m.actions[a]);
        CHECK(inside(parse_big(g.at("value").get<std::string>()), r.gradient[p.param_index(q, a)]));
      }
    }
    ++entries;
  }
  CHECK(entries == 2);
  CHECK(checked == 2 * 5 * (1 + 39));
}

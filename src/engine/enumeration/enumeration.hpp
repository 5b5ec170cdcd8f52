// The enumeration's shared run context: what every strategy (tree.hpp, merged.hpp) uses, the
// model's operators (operators.hpp) and the policy's factors in the run's arithmetic, the jets
// (jets.hpp) and the leaf term that computes H(S0 | Y) (leaf_contribution), the guards, the
// thread pool, and the result.
// Internal to src/engine/; included by the explicit instantiation files run_*.cpp only.
#pragma once
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <exception>
#include <memory>
#include <mutex>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "apx/engine/engine.hpp"
#include "apx/common/error.hpp"
#include "apx/numbers/arith.hpp"
#include "apx/numbers/thread_caches.hpp"
#include "apx/runtime/projection.hpp"
#include "enumeration_count.hpp"
#include "jets.hpp"
#include "operators.hpp"
#include "../score_identity.hpp"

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

template <class A>
class RunContext {
 public:
  using P = typename A::P;
  using R = typename A::R;
  using F = P;  // forward vectors are carried in the weights' type
  using FT = NumberTraits<F>;
  using JetP = Jet<P>;

  // tree_nodes: the exact node count of a tree run (from estimate_work), for the time guard.
  RunContext(const Model& model, const Policy& policy, const EngineOptions& options, double tree_node_count)
      : m(model), p(policy), o(options), ops(model), tree_nodes(tree_node_count) {
    N = m.n_states();
    nA = m.n_actions();
    nO = m.n_obs();
    S = static_cast<int>(m.initial_support.size());
    dim = p.n_params();
    grad = o.gradient || o.hessian;
    hess = o.hessian;
    score = o.derivatives == Derivatives::Score;
    // Without derivatives every weight is a nonnegative mass, so a class may hold the hull of
    // the vectors it merges: sum_h m_h f(alpha_h) lies in (sum_h m_h) f(hull) for any f
    // evaluated in interval arithmetic. Merging then needs no exact test (the fingerprint
    // only chooses what to merge). The score path's count masses (P N_i, P N_i N_j) are
    // nonnegative too, and each contribution is linear in them with coefficients that are
    // functions of the vector: the same argument holds entry by entry. Derivative jets have
    // mixed signs: those runs test exactly.
    bits = o.precision_bits;
    build_factors();
  }

  const Model& m;
  const Policy& p;
  const EngineOptions& o;
  int N, nA, nO, S, dim;
  int bits;  // MPFI precision of the logarithms (exact) and of MPFI intervals
  bool grad, hess;  // the weights carry gradient / Hessian jets (or, with score, count masses)
  bool score;       // Derivatives::Score: jets hold visit-count masses (merged mode; tree mode carries none)
  Operators<F> ops;
  std::vector<std::vector<Factor<P>>> factor;  // [q][a]
  std::vector<std::vector<bool>> allowed;      // pi(a|q) != 0
  double tree_nodes;                           // tree mode's exact node count, for its time guard
  std::chrono::steady_clock::time_point start = std::chrono::steady_clock::now();

  // H = -sum P log r, gradient and Hessian likewise (each divided by ln 2 for bits), from the
  // strategy's sums; pruning's bound widens the enclosures.
  EngineResult result(const Accumulator<A>& acc, const StrategyOutcome& how) const {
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

  double elapsed() const { return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(); }

  // The user's wall-clock limit, enforced while running (0: none); nothing is projected from it.
  void guard_time(const char* what) const {
    if (o.max_seconds > 0 && elapsed() > o.max_seconds)
      throw TimeLimitReached(time_limit_message(what, o.horizon, elapsed(), o.max_seconds));
  }

  void build_factors() {
    int nQ = p.n_memory();
    std::vector<std::vector<P>> pi(nQ, std::vector<P>(nA));
    if (p.has_rational_probabilities()) {
      auto q = p.rational_probabilities();
      for (int s = 0; s < nQ; ++s)
        for (int a = 0; a < nA; ++a) pi[s][a] = A::from_q(q[s][a]);
    } else if constexpr (A::kind == Arithmetic::Exact) {
      throw InputError(p.file, "/parameterization",
                       "exact arithmetic needs rational probabilities, but softmax of these logits is irrational",
                       "use {arithmetic interval} (certified) or give probabilities");
    } else {
      // Softmax enclosed in MPFI at a generous precision, then rounded outward into P.
      for (int s = 0; s < nQ; ++s) {
        std::vector<Mpfi> e(nA);
        Mpfi sum = 0;
        for (int a = 0; a < nA; ++a) {
          e[a] = boost::multiprecision::exp(mpfi_of(p.values[s][a]));
          sum += e[a];
        }
        for (int a = 0; a < nA; ++a) {
          Mpfi v = e[a] / sum;
          pi[s][a] = NumberTraits<P>::from_mpfi(v);
        }
      }
    }
    factor.assign(nQ, std::vector<Factor<P>>(nA));
    allowed.assign(nQ, std::vector<bool>(nA));
    for (int s = 0; s < nQ; ++s)
      for (int b = 0; b < nA; ++b) {
        Factor<P>& f = factor[s][b];
        const auto& r = pi[s];
        f.v = r[b];
        allowed[s][b] = !A::is_zero(r[b]);
        f.g.assign(nA, P(0));
        f.h.assign(static_cast<std::size_t>(nA) * nA, P(0));
        for (int a = 0; a < nA; ++a) f.g[a] = r[b] * (P(a == b ? 1 : 0) - r[a]);
        for (int a = 0; a < nA; ++a)
          for (int c = 0; c < nA; ++c)
            f.h[a * nA + c] = r[b] * (P(a == b ? 1 : 0) - r[a]) * (P(b == c ? 1 : 0) - r[c]) - r[b] * r[c] * (P(a == c ? 1 : 0) - r[a]);
      }
  }

  JetP unit_jet() const {
    JetP u;
    u.v = P(1);
    return u;
  }

  // The score path's weight of a class of histories h, as a jet over the labels i = q * |A| + a:
  // v = sum_h w_h, g_i = sum_h w_h N_i(h), h_ij = sum_h w_h N_i(h) N_j(h) (score_tree.hpp's
  // sums, carried forward for merged mode). One more step with label j and factor pi:
  //   h' = pi (h + e_j g^T + g e_j^T + v e_j e_j^T),  g' = pi (g + v e_j),  v' = pi v.
  void mul_count(JetP& u, int q, int b) const {
    const P& pi = factor[q][b].v;
    if (grad) {
      const int label = q * nA + b;
      auto it = std::lower_bound(u.sup.begin(), u.sup.end(), label);
      if (it == u.sup.end() || *it != label) {
        std::vector<int> sup = u.sup;
        sup.push_back(label);
        std::sort(sup.begin(), sup.end());
        jet_extend(u, sup, hess);
        it = std::lower_bound(u.sup.begin(), u.sup.end(), label);
      }
      const std::size_t j = static_cast<std::size_t>(it - u.sup.begin()), n = u.sup.size();
      if (hess) {
        for (std::size_t i = 0; i < n; ++i) {
          u.h[j * n + i] += u.g[i];
          u.h[i * n + j] += u.g[i];
        }
        u.h[j * n + j] += u.v;
        for (auto& x : u.h) x *= pi;
      }
      u.g[j] += u.v;
      for (auto& x : u.g) x *= pi;
    }
    u.v *= pi;
  }

  // The score path's leaf: a class with count jet u and leaf vector fv adds Phi = u.v phi1 to H's
  // sum, phi1 g_i to A_i (acc.hg) and phi1 h_ij to B_ij (acc.hh, full), phi1 = sum_k f_k log r_k.
  void leaf_score(const JetP& u, const std::vector<F>& fv, Count sequences, Accumulator<A>& acc) const {
    acc.sequences += sequences;
    R phi1(0);
    add_leaf_value(phi1, P(1), fv);
    A::add_mul(acc.hv, u.v, phi1);
    if (!grad) return;
    const std::vector<int>& L = u.sup;
    const std::size_t n = L.size(), D = static_cast<std::size_t>(dim);
    for (std::size_t i = 0; i < n; ++i)
      if (!A::is_zero(u.g[i])) A::add_mul(acc.hg[L[i]], u.g[i], phi1);
    if (hess)
      for (std::size_t i = 0; i < n; ++i)
        for (std::size_t k = 0; k < n; ++k)
          if (!A::is_zero(u.h[i * n + k])) A::add_mul(acc.hh[L[i] * D + L[k]], u.h[i * n + k], phi1);
  }

  // The gradient and the Hessian (upper triangle) of sum_y Phi from A_i = sum_y Phi N_i (in
  // hg) and B_ij = sum_y Phi N_i N_j (full, in hh), in place (score_identity.hpp).
  void assemble_score(Accumulator<A>& acc) const {
    if (!grad) return;
    std::vector<R> pi(static_cast<std::size_t>(dim));
    for (int q = 0; q < p.n_memory(); ++q)
      for (int a = 0; a < nA; ++a) pi[static_cast<std::size_t>(q) * nA + a] = A::to_r(factor[q][a].v);
    score_derivatives(pi, nA, acc.hg, hess ? &acc.hh : nullptr);
  }

  // u <- u * pi(b | q), by the product rule (new values use the old gradient).
  void mul_factor(JetP& u, int q, int b) const {
    const Factor<P>& f = factor[q][b];
    const int base = q * nA;
    if (grad) {
      auto it = std::lower_bound(u.sup.begin(), u.sup.end(), base);
      if (it == u.sup.end() || *it != base) {
        std::vector<int> sup = u.sup;
        for (int a = 0; a < nA; ++a) sup.push_back(base + a);
        std::sort(sup.begin(), sup.end());
        jet_extend(u, sup, hess);
        it = std::lower_bound(u.sup.begin(), u.sup.end(), base);
      }
      const std::size_t b0 = static_cast<std::size_t>(it - u.sup.begin());  // row q's block: b0 .. b0+nA-1
      const std::size_t n = u.sup.size();
      if (hess) {
        for (auto& x : u.h) x *= f.v;
        for (std::size_t i = 0; i < n; ++i) {
          if (A::is_zero(u.g[i])) continue;
          for (int a = 0; a < nA; ++a) {
            NumberTraits<P>::fma_into(u.h[i * n + b0 + a], u.g[i], f.g[a]);
            NumberTraits<P>::fma_into(u.h[(b0 + a) * n + i], u.g[i], f.g[a]);
          }
        }
        for (int a = 0; a < nA; ++a)
          for (int c = 0; c < nA; ++c) NumberTraits<P>::fma_into(u.h[(b0 + a) * n + b0 + c], u.v, f.h[a * nA + c]);
      }
      for (auto& x : u.g) x *= f.v;
      for (int a = 0; a < nA; ++a) NumberTraits<P>::fma_into(u.g[b0 + a], u.v, f.g[a]);
    }
    u.v *= f.v;
  }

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
    f.resize(S);
    P fy(0);
    for (int k = 0; k < S; ++k) {
      f[k] = fv[k];
      fy += f[k];
    }
    const std::vector<int>& L = u.sup;
    const std::size_t n = grad ? L.size() : 0, D = static_cast<std::size_t>(dim);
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
    for (int k = 0; k < S; ++k) {
      if (FT::is_zero(fv[k])) continue;  // P(s0, y) = 0 identically: no term
      // P(s0_k, y) as a jet: u times the constant f_k
      const P pkv = u.v * f[k];
      // r = P(s0|y) = pk / py as a jet, from pk = r * py by the product rule
      const P rv = f[k] / fy;  // = pk / py without u's width entering twice
      const R logr = A::log(rv, bits);
      A::add_mul(acc.hv, pkv, logr);
      if (!grad) continue;
      A::add_mul(flogr, f[k], logr);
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
      if (hess && !(d0 && rg0) && !pyg_ready) {
        for (std::size_t i = 0; i < n; ++i) pyg[i] = ug[i] * fy;
        pyg_ready = true;
      }
      if (hess && !(d0 && rg0))
        for (std::size_t i = 0; i < n; ++i)
          for (std::size_t j = i; j < n; ++j) {
            P rh = (uh[i * n + j] * d - rg[i] * pyg[j] - pyg[i] * rg[j]) / pyv;
            lh[i * n + j] = rh / rv - lg[i] * lg[j];
          }
      // (pk log r)' = pk' log r + pk (log r)';  '' = pk'' log r + pk' (log r)'^T + (log r)' pk'^T + pk (log r)''
      if (!rg0)
        for (std::size_t i = 0; i < n; ++i) NumberTraits<P>::fma_into(acc.pg[L[i]], pkv, lg[i]);
      if (hess && !(d0 && rg0))
        for (std::size_t i = 0; i < n; ++i)
          for (std::size_t j = i; j < n; ++j)  // upper triangle; mirrored in run()
            acc.ph[L[i] * D + L[j]] += ug[i] * f[k] * lg[j] + lg[i] * ug[j] * f[k] + pkv * lh[i * n + j];
    }
    if (shared)
      *shared += flogr;
    else
      add_log_terms(u, flogr, acc);
  }

  // phi += sum_k P(s0_k, y) log P(s0_k | y) for the scalar weight w of the history (the score
  // path's Phi(y)); fv as in leaf_contribution.
  void add_leaf_value(R& phi, const P& w, const std::vector<F>& fv) const {
    // per-thread scratch (an MPFI or rational temporary costs allocations per term), each
    // assigned from this run's values first, so that it carries this run's precision
    thread_local P fy, q, wk;
    thread_local R l;
    fy = fv[0];
    for (int k = 1; k < S; ++k) fy += fv[k];
    for (int k = 0; k < S; ++k) {
      if (FT::is_zero(fv[k])) continue;
      q = fv[k];
      q /= fy;
      wk = w;
      wk *= fv[k];
      A::log_into(l, q, bits);
      A::add_mul(phi, wk, l);
    }
  }

  // acc += u' * flogr and u'' * flogr (upper triangle): the pk' log r and pk'' log r terms.
  void add_log_terms(const JetP& u, const R& flogr, Accumulator<A>& acc) const {
    if (!grad) return;
    const std::vector<int>& L = u.sup;
    const std::size_t n = L.size(), D = static_cast<std::size_t>(dim);
    for (std::size_t i = 0; i < n; ++i)
      if (!A::is_zero(u.g[i])) A::add_mul(acc.hg[L[i]], u.g[i], flogr);
    if (hess)
      for (std::size_t i = 0; i < n; ++i)
        for (std::size_t j = i; j < n; ++j)
          if (!A::is_zero(u.h[i * n + j])) A::add_mul(acc.hh[L[i] * D + L[j]], u.h[i * n + j], flogr);
  }

  void check_interrupt() const {
    if (interrupt_requested()) throw Interrupted();
  }

  void report(double fraction, const std::string& stage) const {
    if (o.progress) o.progress(fraction, stage);
  }

  // Tree mode's fixed task list: prefixes expanded breadth first until there are at least 8
  // (independent of the thread count, so that every thread count adds the same partial sums in
  // the same order). make(task, a, o, alpha) is the child of `task` by action a and observation
  // o, whose forward vector is alpha; Task has depth, q and alpha.
  template <class Task, class Make>
  std::vector<Task> prefix_tasks(Task root, Make make) const {
    std::vector<Task> tasks;
    tasks.push_back(std::move(root));
    while (tasks.size() < 8 && tasks.front().depth < o.horizon) {
      std::vector<Task> next;
      std::vector<F> child;
      for (const Task& n : tasks)
        for (int a = 0; a < nA; ++a) {
          if (!allowed[n.q][a]) continue;
          for (int ob = 0; ob < nO; ++ob)
            if (ops.step(n.alpha, a, ob, child)) next.push_back(make(n, a, ob, child));
        }
      tasks.swap(next);
      if (tasks.empty()) break;
    }
    return tasks;
  }

  // fn(i) for every task i in [0, n) on the worker threads, with progress as tasks finish.
  template <class Fn>
  void run_tasks(std::size_t n, Fn fn) const {
    std::atomic<std::size_t> finished{0};
    const auto t0 = std::chrono::steady_clock::now();
    parallel_for(n, [&](std::size_t i) {
      fn(i);
      const std::size_t done = ++finished;
      if (o.progress && std::chrono::steady_clock::now() - t0 > std::chrono::milliseconds(200))
        report(static_cast<double>(done) / n, "tree");
    });
  }

  // work(i, buffer) for every task i in [0, n) on the worker threads, each into a buffer from a
  // small pool (make() creates one when none is free), then fold(buffer) in task order, which
  // adds the buffer to the totals and zeroes it for reuse: the same sums for every thread count,
  // without one buffer per task (a buffer holds D^2 sums with the Hessian). Workers take tasks
  // in increasing order, so the one waiting for its turn has every earlier task taken by a
  // running worker; a task that throws releases the waiting ones.
  template <class Buffer, class Make, class Work, class Fold>
  void run_tasks_in_order(std::size_t n, Make make, Work work, Fold fold) const {
    std::mutex mutex;
    std::condition_variable folded_cv;
    std::size_t folded = 0;  // tasks [0, folded) are in the totals
    bool failed = false;
    std::vector<std::unique_ptr<Buffer>> pool;
    run_tasks(n, [&](std::size_t i) {
      std::unique_ptr<Buffer> b;
      {
        std::lock_guard<std::mutex> lock(mutex);
        if (!pool.empty()) {
          b = std::move(pool.back());
          pool.pop_back();
        }
      }
      if (!b) b = make();
      try {
        work(i, *b);
      } catch (...) {
        std::lock_guard<std::mutex> lock(mutex);
        failed = true;
        folded_cv.notify_all();
        throw;  // parallel_for rethrows it on the caller
      }
      std::unique_lock<std::mutex> lock(mutex);
      folded_cv.wait(lock, [&] { return folded == i || failed; });
      if (failed) return;
      fold(*b);
      pool.push_back(std::move(b));
      ++folded;
      folded_cv.notify_all();
    });
  }

  // Runs fn(i) for i in [0, n) on the worker threads; exceptions are rethrown on the caller.
  template <class Fn>
  void parallel_for(std::size_t n, Fn fn) const {
    int threads = std::max(1, std::min<int>(o.threads, static_cast<int>(n)));
    std::atomic<std::size_t> next{0};
    std::exception_ptr error;
    std::mutex error_mutex;
    auto worker = [&] {
      [[maybe_unused]] const typename A::ThreadScope scope;  // the arithmetic's per-thread state (rounding)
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
      for (int t = 0; t < threads; ++t)
        pool.emplace_back([&worker] {
          const MpfrThreadCaches caches;  // freed when the worker ends
          worker();
        });
      for (auto& th : pool) th.join();
    }
    if (error) std::rethrow_exception(error);
  }

};

}  // namespace apx::engine

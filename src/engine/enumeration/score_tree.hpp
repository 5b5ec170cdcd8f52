// Tree mode with the score identity (Derivatives::Score, engine.hpp): the weights are scalars,
// and the derivatives come from visit counts. With Phi(y) = sum_s0 P(s0, y) log P(s0 | y) (so
// H = -sum_y Phi(y), in nats) and N_i(y) the visits of label i = q * |A| + a along y:
//   A_i    = sum_y Phi N_i      (each edge labelled i adds the Phi of its subtree)
//   B_ij   = sum_y Phi N_i N_j  (each edge labelled j adds its subtree's Phi once to B_jj and
//                                once to B_ij and B_ji for every edge i above it)
// from which score_identity.hpp makes the gradient and Hessian of -H. Internal to src/engine/;
// instantiated per arithmetic in run_*.cpp. Merged mode carries the same sums as count-mass
// jets (DerivativeCarrier::mul_count, leaf_score: carrier.hpp) and assembles them alike (assemble_score).
#pragma once
#include "enumeration.hpp"

namespace apx::engine {

template <class A>
class ScoreTreeRun {
 public:
  using P = typename A::P;
  using R = typename A::R;
  using F = P;
  using JetP = Jet<P>;
  explicit ScoreTreeRun(const RunContext<A>& c) : c_(c), D_(c.dim), grad_(c.o.gradient || c.o.hessian), hess_(c.o.hessian) {}

  StrategyOutcome run(Accumulator<A>& acc) {
    run_tree(acc);
    StrategyOutcome how;
    how.mode = "tree";
    how.classes = work_done_.load();
    return how;
  }

 private:
  const RunContext<A>& c_;
  const int D_;
  const bool grad_, hess_;
  std::atomic<std::uint64_t> work_done_{0};

  // One task's sums: its Phi (in acc.hv), its sequences, A and B.
  struct Sums {
    Accumulator<A> acc;
    std::vector<R> a, b;  // A_i; B_ij row-major (full: both orders added)
  };

  void init(Sums& s) const {
    s.acc.init(D_, false, false);
    if (grad_) s.a.assign(D_, R(0));
    if (hess_) s.b.assign(static_cast<std::size_t>(D_) * D_, R(0));
  }

  // Edge `label` at depth `depth` (labels[0..depth) above it) carries phi.
  void add_edge(Sums& s, const int* labels, int depth, int label, const R& phi) const {
    if (!grad_) return;
    s.a[label] += phi;
    if (!hess_) return;
    const std::size_t D = static_cast<std::size_t>(D_), j = static_cast<std::size_t>(label);
    s.b[j * D + j] += phi;
    for (int t = 0; t < depth; ++t) {
      const std::size_t i = static_cast<std::size_t>(labels[t]);
      s.b[i * D + j] += phi;
      s.b[j * D + i] += phi;
    }
  }

  // Phi of the subtree below (depth, q, alpha) reached with weight w; labels[0..depth) the
  // edges above.
  R dfs(int depth, int q, const std::vector<F>& alpha, const P& w, int* labels, Sums& s) {
    if ((++work_done_ & 1023u) == 0) {
      c_.check_interrupt();
      c_.guard_time("tree mode");
    }
    thread_local std::vector<std::vector<F>> children;
    if (children.size() < static_cast<std::size_t>(c_.o.horizon) + 1) children.resize(c_.o.horizon + 1);
    std::vector<F>& child = children[depth];
    R total(0);
    for (int a = 0; a < c_.nA; ++a) {
      if (!c_.carrier.allowed[q][a]) continue;
      const P wa = w * c_.carrier.factor[q][a].v;
      const int label = q * c_.nA + a;
      R phi(0);
      if (depth == c_.o.horizon) {
        for (int o = 0; o < c_.nO; ++o)
          if (c_.ops.leaf_vector(alpha, a, o, child)) {
            c_.leaf.add_leaf_value(phi, wa, child);
            ++s.acc.sequences;
          }
      } else {
        labels[depth] = label;
        for (int o = 0; o < c_.nO; ++o)
          if (c_.ops.step(alpha, a, o, child)) phi += dfs(depth + 1, c_.p.next[q][o], child, wa, labels, s);
      }
      add_edge(s, labels, depth, label, phi);
      total += phi;
    }
    return total;
  }

  struct Task {
    int depth, q;
    std::vector<F> alpha;
    P w;
    std::vector<int> labels;  // the prefix's edges
  };

  void run_tree(Accumulator<A>& acc) {
    const std::vector<Task> tasks =
        c_.prefix_tasks(Task{0, 0, c_.ops.initial, P(1), {}}, [&](const Task& n, int a, int o, const std::vector<F>& alpha) {
          std::vector<int> labels = n.labels;
          labels.push_back(n.q * c_.nA + a);
          return Task{n.depth + 1, c_.p.next[n.q][o], alpha, P(n.w * c_.carrier.factor[n.q][a].v), std::move(labels)};
        });
    acc.init(D_, grad_, hess_);
    c_.template run_tasks_in_order<Sums>(
        tasks.size(),
        [&] {
          auto s = std::make_unique<Sums>();
          init(*s);
          return s;
        },
        [&](std::size_t i, Sums& s) {
          std::vector<int> labels(static_cast<std::size_t>(c_.o.horizon) + 1, 0);
          std::copy(tasks[i].labels.begin(), tasks[i].labels.end(), labels.begin());
          s.acc.hv = dfs(tasks[i].depth, tasks[i].q, tasks[i].alpha, tasks[i].w, labels.data(), s);
          // the prefix's own edges: each carries this task's Phi
          for (int t = 0; t < tasks[i].depth; ++t) add_edge(s, labels.data(), t, labels[t], s.acc.hv);
        },
        [&](Sums& s) {
          acc.hv += s.acc.hv;
          acc.sequences += s.acc.sequences;
          s.acc.sequences = 0;
          for (std::size_t k = 0; k < s.a.size(); ++k) acc.hg[k] += s.a[k], s.a[k] = 0;  // in place: limbs kept
          for (std::size_t k = 0; k < s.b.size(); ++k) acc.hh[k] += s.b[k], s.b[k] = 0;
        });
    c_.carrier.assemble_score(acc);
  }
};

}  // namespace apx::engine

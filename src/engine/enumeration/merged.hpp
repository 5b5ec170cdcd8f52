// Merged mode: level by level, histories with proportional futures merge into one class (their
// forward vectors, normalised, are equal), so the work grows with the distinct classes, not
// the sequences. Exact and double runs compare keys directly; interval runs merge through the
// filtered equality of numbers/filtered.hpp (fingerprints mod p, interval overlap, then the
// exact vectors). Internal to src/engine/; instantiated per arithmetic in run_*.cpp.
#pragma once
#include <memory>
#include <optional>
#include <unordered_map>

#include "apx/numbers/filtered.hpp"
#include "enumeration.hpp"

namespace apx::engine {

struct MergeStats {
  std::uint64_t filtered = 0;      // candidate merges the intervals ruled out
  std::uint64_t exact_checks = 0;  // candidate merges decided by exact rationals
  std::uint64_t hull_merges = 0;   // merges by fingerprint, the class vector widened to the hull
};

template <class A>
class MergedRun {
 public:
  using P = typename A::P;
  using R = typename A::R;
  using F = P;  // forward vectors are carried in the weights' type
  using FT = NumberTraits<F>;
  using JetP = Jet<P>;

  explicit MergedRun(const RunContext<A>& c) : c_(c) {
    // Without derivatives every weight is a nonnegative mass, so a class may hold the hull of
    // the vectors it merges: sum_h m_h f(alpha_h) lies in (sum_h m_h) f(hull) for any f
    // evaluated in interval arithmetic. Merging then needs no exact test (the fingerprint
    // only chooses what to merge). Derivative jets have mixed signs: those runs test exactly.
    hull_merge_ = kFiltered && c_.carrier.weights_nonnegative();  // (carrier.hpp)
    build_operators();
  }

  StrategyOutcome run(Accumulator<A>& acc) {
    run_merged(acc);
    c_.carrier.finish(acc);
    StrategyOutcome how;
    how.mode = "merged";
    how.classes = classes_;
    how.work = work_;
    how.exact_checks = stats_.exact_checks;
    how.hull_merges = stats_.hull_merges;
    how.pruned_mass = pruned_mass_;
    return how;
  }

 private:
  const RunContext<A>& c_;
  bool hull_merge_ = false;
  double pruned_mass_ = 0;  // upper bound on the probability of the histories pruned
  // Interval forward vectors merge through a filter: equal fingerprints mod p, overlapping
  // intervals, then the exact rational vectors (recomputed along the stored path) decide.
  static constexpr bool kFiltered = FT::is_interval;
  std::optional<Operators<Rational>> exact_ops_;
  std::optional<Operators<Zp>> modp_ops_;
  bool modp_ok_ = true;  // false when a model denominator is divisible by p: then nothing merges
  std::uint64_t classes_ = 0;
  double work_ = 0;  // bytes of every level built (StrategyOutcome::work)
  MergeStats stats_;

  void build_operators() {
    if constexpr (kFiltered) {
      exact_ops_.emplace(c_.m);
      modp_ops_.emplace(c_.m);
      for (int a = 0; a < c_.m.n_actions(); ++a)
        for (const auto& row : c_.m.transition_of(a))
          for (const auto& x : row) modp_ok_ = modp_ok_ && Zp::of(x).has_value();
      for (const auto& rows : c_.m.emission)
        for (const auto& row : rows)
          for (const auto& x : row) modp_ok_ = modp_ok_ && Zp::of(x).has_value();
      for (const auto& x : c_.m.initial) modp_ok_ = modp_ok_ && Zp::of(x).has_value();
    }
  }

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
      int a = path[t] / c_.nO, o = path[t] % c_.nO;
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

  // Whether a new child equals an existing class, CGAL's Filtered_predicate shape: equal
  // fingerprints mod p (necessary), then the interval filter, and only where it cannot decide
  // the exact vectors (certified merging with interval forward vectors).
  bool filtered_same(const Class& e, const std::vector<F>& alpha, const Fingerprint& key, bool leaf,
                     MergeStats& stats) const {
    const bool keys_agree = e.key.mergeable && key.mergeable && e.key.fp == key.fp;
    if (hull_merge_) {  // no exact test: the fingerprint chooses what to merge, the hull keeps it sound
      if (keys_agree) ++stats.hull_merges;
      return keys_agree;
    }
    FilterStage stage;
    const bool same = filtered_equal(keys_agree, e.alpha, alpha, [&] {
      if (!e.exact) e.exact = std::make_shared<const std::vector<Rational>>(exact_vector(e.key.path, leaf));
      return *e.exact == exact_vector(key.path, leaf);
    }, stage);
    if (stage == FilterStage::Exact)
      ++stats.exact_checks;
    else if (stage == FilterStage::Interval && !same)
      ++stats.filtered;
    return same;
  }

  static std::size_t class_bytes(const Class& c) {
    std::size_t b = sizeof(Class) + 64 /* hash index */ + c.u.sup.size() * sizeof(int) + NumberTraits<P>::bytes(c.u.v);
    for (const auto& x : c.alpha) b += NumberTraits<F>::bytes(x);
    for (const auto& x : c.u.g) b += NumberTraits<P>::bytes(x);
    for (const auto& x : c.u.h) b += NumberTraits<P>::bytes(x);
    return b;
  }

  struct Level {
    const MergedRun* run = nullptr;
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
          same = run->filtered_same(e, alpha, key, leaf, stats);
        } else {
          for (std::size_t i = 0; i < e.alpha.size() && same; ++i) same = FT::same_key(e.alpha[i], alpha[i]);
        }
        if (!same) continue;
        if constexpr (kFiltered)
          if (run->hull_merge_)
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
    F s = FT::from_rational(Rational(0));
    for (const auto& x : v) s += x;
    if constexpr (kFiltered)
      if (point_scale) {
        F mid = FT::midpoint(s);
        if (!FT::is_zero(mid) && std::isfinite(NumberTraits<F>::upper(mid))) s = mid;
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

  // Refuses as soon as the classes built exceed --max-work or the levels held exceed the memory
  // budget: counts, not projections, taken after each batch (whose sizes are fixed), so the same
  // run stops at the same place on every machine; and at the user's wall-clock limit.
  void guard_classes(int depth, std::size_t in_level, std::size_t held_bytes) {
    const double done = static_cast<double>(classes_ + in_level);
    std::ostringstream msg;
    if (done > c_.o.max_work) {
      msg << "merged enumeration at horizon " << c_.o.horizon << " built more than " << c_.o.max_work << " classes ("
          << in_level << " at depth " << depth << " so far), over {max_work} " << c_.o.max_work << "; a horizon below "
          << depth << " fits, or {mode bounds} (" << bounds_mode_computes(c_.hess) << "), or raise {max_work}";
      throw WorkRefused(msg.str());
    }
    if (static_cast<double>(held_bytes) > max_memory_) {
      msg << "merged enumeration at horizon " << c_.o.horizon << " holds " << held_bytes / 1048576 << " MiB at depth "
          << depth << " (" << in_level << " classes), over the memory budget of "
          << static_cast<long long>(max_memory_ / 1048576) << " MiB; a horizon below " << depth
          << " fits, or {mode bounds} (" << bounds_mode_computes(c_.hess) << ", little memory), or raise {max_memory}";
      throw WorkRefused(msg.str());
    }
    c_.guard_time("merged enumeration");
  }
  double max_memory_ = 0;
  LevelProjection levels_{1};  // merged mode: one level per depth (the last with the leaves)
  double level_start_ = 0;     // c_.elapsed() when the current level began
  double within_ = 0;          // how much of the current level is done, 0..1

  void begin_level() { level_start_ = c_.elapsed(); within_ = 0; }
  void end_level(std::size_t size) { levels_.level_done(c_.elapsed() - level_start_, static_cast<double>(size)); }

  // Certified truncation: drops the lightest classes of a level while their total probability
  // stays within this level's share of --prune-mass. Every history below a dropped class has
  // 0 <= H(S0|Y=y) <= log|S0| and |d log P(y)/d theta| <= T + 1, so what was dropped adds at
  // most mass * log|S0| to H and mass * log|S0| * (T + 1) to each gradient entry; run() widens
  // the enclosures by exactly that.
  void prune(Level& level, int levels_left) {
    const double budget = (c_.o.prune_mass - pruned_mass_) / std::max(1, levels_left);
    if (!(budget > 0)) return;
    const std::size_t n = level.classes.size();
    std::vector<double> mass(n);
    std::vector<std::size_t> order(n);
    for (std::size_t i = 0; i < n; ++i) {
      mass[i] = NumberTraits<P>::upper(level.classes[i].u.v);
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

  // A child of a class: its normalised vector and what it is merged by.
  struct Child {
    int q;
    std::vector<F> alpha;
    P scale;
    std::size_t weight;  // index into the chunk's weights
    Count count;
    std::size_t hash;
    Fingerprint key;
  };

  // Class cl's children under every allowed action (with `partitions` > 1, those whose hash is
  // in `part`), and each action's weight jet once one of its children is kept; `child` and
  // `child_fp` are scratch.
  void expand_class(const Class& cl, bool last, std::size_t partitions, std::size_t part, std::vector<Child>& out,
                    std::vector<JetP>& weights, std::vector<F>& child, std::vector<Zp>& child_fp) {
    for (int a = 0; a < c_.nA; ++a) {
      if (!c_.carrier.allowed[cl.q][a]) continue;
      JetP ua = cl.u;
      c_.carrier.step(ua, cl.q, a);
      bool used = false;
      for (int o = 0; o < c_.nO; ++o) {
        bool any = last ? c_.ops.leaf_vector(cl.alpha, a, o, child) : c_.ops.step(cl.alpha, a, o, child);
        if (!any) continue;
        int q2 = last ? 0 : c_.p.next[cl.q][o];  // a leaf's future is empty: only its posterior matters
        Child c2{q2, child, P(0), weights.size(), cl.count, 0, {}};
        if constexpr (kFiltered) {
          if (last)
            modp_ops_->leaf_vector(cl.key.fp, a, o, child_fp);
          else
            modp_ops_->step(cl.key.fp, a, o, child_fp);
          c2.key.fp = child_fp;
          if (!hull_merge_) {  // the path recomputes exact vectors; hull merging needs none
            c2.key.path = cl.key.path;
            c2.key.path.push_back(static_cast<std::uint16_t>(a * c_.nO + o));
          }
          c2.key.mergeable = cl.key.mergeable;
        }
        c2.scale = normalise(c2.alpha, q2, c2.hash, c2.key, hull_merge_);
        if (partitions > 1 && (c2.hash >> 7) % partitions != part) continue;
        out.push_back(std::move(c2));
        used = true;
      }
      if (used) weights.push_back(std::move(ua));
    }
  }

  // The children of every class of `cur` (one step; `last`: the leaf step), merged into a new
  // level. With partitions > 1 only the children whose hash falls in `part` are kept: the
  // level is then built in several passes, each holding a share of it.
  Level expand_level(const Level& cur, int depth, bool last, std::size_t partitions, std::size_t part) {
    constexpr std::size_t kChunk = 32;  // fixed: results do not depend on the thread count
    Level next;
    next.hess = c_.hess;
    next.run = this;
    next.leaf = last;
    std::size_t n = cur.classes.size();
    // Batches of parents, each expanded in parallel and merged in parent order (so the batch
    // size changes nothing in the result); small at first, so that the guards and the progress
    // see a slow level early, then doubled up to 64 chunks: fixed sizes, so that the guards
    // stop a run at the same class on every machine.
    std::size_t batch = kChunk * 4;
    // A batch's children are held whole before they merge, outside the guard's count: at most
    // a quarter of the memory budget, each parent's nA x nO children taken as large as the
    // level's mean class (a count, not a measurement: the same batches on every machine).
    const double per_parent = n == 0 ? 0.0 : static_cast<double>(cur.bytes) / n * c_.nA * c_.nO;
    const std::size_t max_batch =
        per_parent > 0 ? std::max<std::size_t>(kChunk, static_cast<std::size_t>(0.25 * max_memory_ / per_parent)) : SIZE_MAX;
    for (std::size_t b0 = 0; b0 < n; b0 += batch) {
      if (b0 > 0 && batch < kChunk * 64) batch *= 2;
      batch = std::min(batch, max_batch);
      std::size_t b1 = std::min(n, b0 + batch);
      std::size_t chunks = (b1 - b0 + kChunk - 1) / kChunk;
      // Parallel: the children's normalised vectors and the weight jet of each (parent, action);
      // sequential, in parent order: merging, so that sums do not depend on the thread count.
      std::vector<std::vector<Child>> out(chunks);
      std::vector<std::vector<JetP>> weights(chunks);
      c_.parallel_for(chunks, [&](std::size_t c) {
        c_.check_interrupt();
        std::vector<F> child;
        std::vector<Zp> child_fp;
        for (std::size_t i = b0 + c * kChunk; i < std::min(b1, b0 + (c + 1) * kChunk); ++i)
          expand_class(cur.classes[i], last, partitions, part, out[c], weights[c], child, child_fp);
      });
      for (std::size_t c = 0; c < chunks; ++c)
        for (auto& c2 : out[c])
          next.insert(c2.q, std::move(c2.alpha), c2.hash, c2.count, weights[c][c2.weight], c2.scale, std::move(c2.key));
      within_ = within_lo_ + (within_hi_ - within_lo_) * static_cast<double>(b1) / n;
      guard_classes(depth + 1, next.classes.size() * partitions, cur.bytes + next.bytes);
      c_.report(levels_.fraction(within_, c_.elapsed() - level_start_),
             "depth " + std::to_string(depth) + (partitions > 1 ? " part " + std::to_string(part + 1) + "/" + std::to_string(partitions) : ""));
    }
    work_ += static_cast<double>(next.bytes);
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
      c_.parallel_for(count, [&](std::size_t b) {
        c_.check_interrupt();
        const std::size_t c = c0 + b;
        parts[b] = Accumulator<A>();
        parts[b].init(c_.dim, c_.grad, c_.hess);
        for (std::size_t i = c * kLeafChunk; i < std::min(n, (c + 1) * kLeafChunk); ++i)
          c_.carrier.leaf(leaves.classes[i].u, leaves.classes[i].alpha, leaves.classes[i].count, parts[b]);
      });
      for (std::size_t b = 0; b < count; ++b) acc.add(parts[b]);
    }
  }

  double within_lo_ = 0, within_hi_ = 1;  // the share of the current level an expand_level call covers

  void run_merged(Accumulator<A>& acc) {
    const int T = c_.o.horizon;
    max_memory_ = c_.o.max_memory > 0 ? c_.o.max_memory : default_max_memory();
    levels_ = LevelProjection(std::max(1, T));
    begin_level();
    Level cur;
    cur.hess = c_.hess;
    cur.run = this;
    {
      std::vector<F> alpha = c_.ops.initial;
      std::size_t hash = 0;
      Fingerprint key;
      if constexpr (kFiltered) {
        key.fp = modp_ops_->initial;
        key.mergeable = modp_ok_;
      }
      normalise(alpha, 0, hash, key);  // mu0 already sums to 1
      cur.insert(0, std::move(alpha), hash, 1, c_.carrier.unit(), P(1), std::move(key));
    }
    // Levels 1 .. T - 1 in full; level T (the largest one kept) in hash partitions sized to the
    // memory budget, each expanded to its leaves and added before the next is built.
    std::size_t prev_size = 0;  // level T - 2's size, for the projection of level T
    for (int depth = 0; depth + 1 < T; ++depth) {
      classes_ += cur.classes.size();
      Level next = expand_level(cur, depth, false, 1, 0);
      if (c_.o.prune_mass > 0) prune(next, T - depth);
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
      if (c_.o.prune_mass > 0) prune(level_t, static_cast<int>(partitions - part));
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

}  // namespace apx::engine

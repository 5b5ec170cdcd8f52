// Bounds mode's exchange: how a level's children reach the node they merge into, in one
// process (LocalExchange) or over MPI ranks (RankExchange). The induction's one merge loop
// (BeliefInduction::build_next) runs over either:
//   collect(t, share)     every child of level t keyed, its parent's edge recorded, the keys
//                         sorted by (hash, memory state, origin): size(), same(i, k), hash(i), q(i)
//   check_distinct(s, n)  the step's distinct beliefs against --max-beliefs
//   fetch(t, i)           the members [i, end) of this round, whole nodes, made available
//   bring(t, k, g)        member k's vector into the induction's f_ and its rule terms added; it
//                         merges into node g; returns the scale to divide the vector by
//   more(i)               whether any process has members left after i
//   finish(t)             the nodes' indices back to their parents' edges
// and serves the backward pass (child_values), the walks over the levels (route), the counts
// (level_nodes, distinct, total_leaves) and the root's value (root_value).
//
// Over ranks, each level is the ranks' shares concatenated in rank order, one process's level
// in its order: a node belongs to the owner of its merge key's hash, and one process orders
// nodes by that hash. first_[t][r] is rank r's first node's global index at level t; edge_child
// holds global indices. A child is made by its parent's rank and sent to its owner with its
// vector already divided by its scale (the same bits the owner's division would give), which
// merges it with the same operations in the same order as one process: members sorted by
// (hash, memory state, parent rank, edge position) are one process's (hash, memory state,
// edge position). Every message goes through apx/common/bytes.hpp.
// Internal to src/engine/bounds/.
#pragma once
#include <algorithm>
#include <cstdint>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include "apx/common/bytes.hpp"
#include "apx/common/error.hpp"
#include "apx/runtime/ranks.hpp"
#include "block_sums.hpp"
#include "level_store.hpp"

namespace apx::engine {

// A walk's items: (node of level t by global index, payload) in, (local index, payload) out.
using RouteItems = std::vector<std::pair<std::uint64_t, std::vector<int>>>;
using RoutedItems = std::vector<std::pair<std::size_t, std::vector<int>>>;

template <class Induction>
class LocalExchange {
 public:
  explicit LocalExchange(Induction& in) : in_(in) {}

  void collect(int t, double children_share) {
    BeliefLevel& cur = in_.levels_[t];
    tuples_.clear();
    cur.edge_start.assign(1, 0);
    for (std::size_t n = 0; n < cur.n(); ++n)
      in_.node_children(t, n, children_share, [&](int, double, std::uint32_t q, std::uint64_t h) {
        tuples_.push_back({h, static_cast<std::uint32_t>(tuples_.size()), static_cast<std::uint32_t>(n), q});
      });
    // one node per (hash, memory state): a hash collision only merges more (still sound), but
    // distinct memory states must never share a node
    std::sort(tuples_.begin(), tuples_.end(), [](const Tuple& a, const Tuple& b) {
      return a.hash != b.hash ? a.hash < b.hash : a.q != b.q ? a.q < b.q : a.pos < b.pos;
    });
    cur.edge_child.assign(tuples_.size(), 0);
    cur.edge_scale.assign(tuples_.size(), 0.0);
  }
  std::size_t size() const { return tuples_.size(); }
  bool same(std::size_t i, std::size_t k) const { return tuples_[i].hash == tuples_[k].hash && tuples_[i].q == tuples_[k].q; }
  std::uint64_t hash(std::size_t i) const { return tuples_[i].hash; }
  std::uint32_t q(std::size_t i) const { return tuples_[i].q; }
  void check_distinct(int step, std::size_t distinct) const {
    in_.monitor_.check_beliefs(step, static_cast<double>(distinct), false);
  }
  std::size_t fetch(int, std::size_t) const { return tuples_.size(); }  // every member is here
  // the member made again from its parent, as when its key was
  double bring(int t, std::size_t k, std::size_t g) {
    BeliefLevel& cur = in_.levels_[t];
    const Tuple& tu = tuples_[k];
    const int ao = cur.edge_ao[tu.pos];
    const double c = in_.child(cur, tu.parent, ao);
    cur.edge_child[tu.pos] = static_cast<std::uint32_t>(g);
    cur.edge_scale[tu.pos] = c;
    in_.add_member_terms(t, cur, tu.parent, ao, c);
    return c;
  }
  bool more(std::size_t) const { return false; }
  void finish(int) { std::vector<Tuple>().swap(tuples_); }
  void abandon() { std::vector<Tuple>().swap(tuples_); }  // a frontier level over its budget: nothing built

  std::uint64_t level_nodes(int t) const { return in_.levels_[t].n(); }
  void child_values(int) {}
  double child_value(int t, std::size_t e) const { return in_.levels_[t + 1].value[in_.levels_[t].edge_child[e]]; }
  RoutedItems route(int, const RouteItems& items) const {
    RoutedItems mine;
    mine.reserve(items.size());
    for (const auto& [node, payload] : items) mine.emplace_back(static_cast<std::size_t>(node), payload);
    return mine;
  }
  std::uint64_t distinct(std::vector<std::uint64_t>& keys) const { return count_distinct(keys); }
  std::uint64_t total_leaves(std::uint64_t leaves) const { return leaves; }
  double root_value(double value) const { return value; }

  // The number of distinct keys (consumed).
  static std::uint64_t count_distinct(std::vector<std::uint64_t>& keys) {
    std::sort(keys.begin(), keys.end());
    const auto distinct = static_cast<std::uint64_t>(std::unique(keys.begin(), keys.end()) - keys.begin());
    std::vector<std::uint64_t>().swap(keys);
    return distinct;
  }

 private:
  // A child of level t: its merge key, where it sits among the edges, its parent and memory.
  struct Tuple {
    std::uint64_t hash;
    std::uint32_t pos;  // edge position, parent-major in (a, o) order
    std::uint32_t parent;
    std::uint32_t q;  // the child's memory state
  };
  Induction& in_;
  std::vector<Tuple> tuples_;
};

template <class Induction>
class RankExchange {
 public:
  RankExchange(Induction& in, int channel, std::size_t levels) : in_(in), channel_(channel), R_(ranks::size()), me_(ranks::rank()) {
    if (static_cast<std::uint64_t>(R_) > kBuckets)
      throw WorkRefused("bounds mode spreads each level over at most " + std::to_string(kBuckets) + " MPI ranks (its hash buckets), not " +
                        std::to_string(R_) + "; run with fewer ranks (more memory each)");
    first_.assign(levels, std::vector<std::uint64_t>());
  }

  // A frontier run grows level by level (BoundsOptions::frontier).
  void ensure_levels(std::size_t levels) {
    if (first_.size() < levels) first_.resize(levels);
  }

  // The root is rank 0's: the others hold an empty level 0.
  void root(BeliefLevel& level0) {
    first_[0].assign(R_ + 1, 1);
    first_[0][0] = 0;
    if (me_ != 0) {
      level0 = BeliefLevel();
      level0.start.assign(1, 0);
    }
  }

  // Every child's key goes to its owner in batches of parents, with where it came from.
  void collect(int t, double children_share) {
    BeliefLevel& cur = in_.levels_[t];
    sent_before_ = ranks::bytes_sent(channel_);
    std::vector<ranks::Bytes> in(R_);
    dest_.clear();
    parent_.clear();
    cur.edge_start.assign(1, 0);
    cur.edge_scale.clear();
    for (std::size_t n = 0;;) {
      std::vector<ByteWriter> out(R_);
      for (std::size_t batch = 0; n < cur.n() && batch < kBatchBytes; ++n)
        in_.node_children(t, n, children_share, [&](int, double c, std::uint32_t q, std::uint64_t h) {
          const int r = owner_of(h);
          out[r].field(h), out[r].field(static_cast<std::uint32_t>(dest_.size())), out[r].field(q);
          batch += sizeof h + 2 * sizeof q;
          dest_.push_back(static_cast<std::uint32_t>(r));
          parent_.push_back(static_cast<std::uint32_t>(n));
          cur.edge_scale.push_back(c);
        });
      const std::vector<ranks::Bytes> got = all_to_all(out);
      for (int r = 0; r < R_; ++r) in[r].insert(in[r].end(), got[r].begin(), got[r].end());
      if (!ranks::any(channel_, n < cur.n())) break;
    }
    arrivals_.clear();
    node_of_.assign(R_, {});
    for (int r = 0; r < R_; ++r) {
      std::uint32_t nth = 0;
      for (ByteReader p(in[r], "bounds mode over ranks: the keys"); !p.done();) {
        Arrival a{};
        a.hash = p.take<std::uint64_t>(), a.pos = p.take<std::uint32_t>(), a.q = p.take<std::uint32_t>();
        a.src = static_cast<std::uint32_t>(r), a.nth = nth++;
        arrivals_.push_back(a);
      }
      node_of_[r].resize(nth);
      ranks::Bytes().swap(in[r]);
    }
    std::sort(arrivals_.begin(), arrivals_.end(), [](const Arrival& a, const Arrival& b) {
      return a.hash != b.hash ? a.hash < b.hash : a.q != b.q ? a.q < b.q : a.src != b.src ? a.src < b.src : a.pos < b.pos;
    });
    cur.edge_child.assign(dest_.size(), 0);
  }
  std::size_t size() const { return arrivals_.size(); }
  bool same(std::size_t i, std::size_t k) const { return arrivals_[i].hash == arrivals_[k].hash && arrivals_[i].q == arrivals_[k].q; }
  std::uint64_t hash(std::size_t i) const { return arrivals_[i].hash; }
  std::uint32_t q(std::size_t i) const { return arrivals_[i].q; }
  void check_distinct(int step, std::size_t distinct) const {
    const std::uint64_t most = ranks::max(channel_, static_cast<std::uint64_t>(distinct));
    in_.monitor_.check_beliefs(step, static_cast<double>(most), true);
  }

  // In rounds of whole nodes, so that no rank holds more than a round's vectors beyond its
  // share of the level: each owner asks the parents' ranks for its next members' vectors (and
  // the rule's terms), which they make again as one process does when it merges.
  std::size_t fetch(int t, std::size_t i) {
    const BeliefLevel& cur = in_.levels_[t];
    std::size_t end = std::min(arrivals_.size(), i + kMembersPerRound);
    while (end < arrivals_.size() && end > i && same(end, end - 1)) ++end;
    std::vector<ByteWriter> ask(R_);
    for (std::size_t k = i; k < end; ++k) ask[arrivals_[k].src].field(arrivals_[k].pos);
    const std::vector<ranks::Bytes> asked = all_to_all(ask);
    std::vector<ByteWriter> answer(R_);  // per asked edge: the child's vector divided by its scale, the rule's terms
    for (int r = 0; r < R_; ++r)
      for (ByteReader p(asked[r], "bounds mode over ranks: the members asked"); !p.done();) {
        const auto e = p.take<std::uint32_t>();
        if (e >= dest_.size()) throw std::logic_error("bounds mode over ranks: a child asked of an edge not made");
        const double c = in_.child(cur, parent_[e], cur.edge_ao[e]);
        ByteWriter& b = answer[r];
        b.field(static_cast<std::uint16_t>(in_.touched_.size()));
        for (int x : in_.touched_) b.field(static_cast<std::uint16_t>(x));
        for (int x : in_.touched_) b.field(in_.f_[x] / c);
        ByteWriter terms;
        in_.write_member_terms(t, cur, parent_[e], cur.edge_ao[e], c, terms);
        b.field(static_cast<std::uint32_t>(terms.size()));
        b.raw(terms.bytes().data(), terms.size());
        in_.clear_f();
      }
    answers_ = all_to_all(answer);
    at_.clear();
    for (int r = 0; r < R_; ++r) at_.emplace_back(answers_[r], "bounds mode over ranks: the members");
    return end;
  }
  double bring(int, std::size_t k, std::size_t g) {
    const Arrival& a = arrivals_[k];
    ByteReader& p = at_[a.src];
    const auto nnz = p.take<std::uint16_t>();
    index_.resize(nnz);
    for (std::uint16_t& x : index_) x = p.take<std::uint16_t>();
    for (std::uint16_t x : index_) in_.touch(x, p.take<double>());
    ByteReader terms = p.part(p.take<std::uint32_t>());
    in_.read_member_terms(terms);  // as one process would have added them, in the same order
    node_of_[a.src][a.nth] = static_cast<std::uint32_t>(g);
    return 1.0;  // the vector came divided
  }
  bool more(std::size_t i) const { return ranks::any(channel_, i < arrivals_.size()); }

  // Level t + 1's global indices, sent back to each child's parent in the order it came.
  // A frontier level over its budget, on every rank alike: the keys collected are dropped.
  void abandon() {
    std::vector<Arrival>().swap(arrivals_);
    at_.clear();
    std::vector<ranks::Bytes>().swap(answers_);
  }
  void finish(int t) {
    BeliefLevel& cur = in_.levels_[t];
    std::vector<Arrival>().swap(arrivals_);
    at_.clear();
    std::vector<ranks::Bytes>().swap(answers_);
    const std::vector<std::uint64_t> counts = ranks::all_gather(channel_, in_.levels_[t + 1].count);
    std::vector<std::uint64_t>& first = first_[t + 1];
    first.assign(R_ + 1, 0);
    for (int r = 0; r < R_; ++r) first[r + 1] = first[r] + counts[r];
    if (first[R_] > std::numeric_limits<std::uint32_t>::max()) in_.monitor_.refuse(t + 1, static_cast<double>(first[R_]), false);
    std::vector<ByteWriter> back(R_);
    for (int r = 0; r < R_; ++r)
      for (std::uint32_t local : node_of_[r]) back[r].field(static_cast<std::uint32_t>(first[me_] + local));
    const std::vector<ranks::Bytes> index = all_to_all(back);
    std::vector<ByteReader> at;
    for (int r = 0; r < R_; ++r) at.emplace_back(index[r], "bounds mode over ranks: the nodes' indices");
    for (std::size_t e = 0; e < dest_.size(); ++e) cur.edge_child[e] = at[dest_[e]].take<std::uint32_t>();
    exchanged_.push_back(ranks::sum(channel_, ranks::bytes_sent(channel_) - sent_before_));
  }

  std::uint64_t level_nodes(int t) const { return first_[t][R_]; }

  // The values of level t's edges' children (level t + 1's, computed), from their owners: each
  // rank asks for the nodes its edges name, in edge order, and the owners answer in that order.
  void child_values(int t) {
    const BeliefLevel& cur = in_.levels_[t];
    const BeliefLevel& nxt = in_.levels_[t + 1];
    const std::vector<std::uint64_t>& first = first_[t + 1];
    const std::size_t edges = cur.edge_child.size();
    std::vector<std::uint32_t> from(edges);
    std::vector<ByteWriter> ask(R_);
    for (std::size_t e = 0; e < edges; ++e) {
      const int r = owner_at(first, cur.edge_child[e]);
      from[e] = static_cast<std::uint32_t>(r);
      ask[r].field(static_cast<std::uint32_t>(cur.edge_child[e] - first[r]));
    }
    const std::vector<ranks::Bytes> asked = all_to_all(ask);
    std::vector<ByteWriter> answer(R_);
    for (int r = 0; r < R_; ++r)
      for (ByteReader p(asked[r], "bounds mode over ranks: the values asked"); !p.done();) {
        const auto local = p.take<std::uint32_t>();
        if (local >= nxt.n()) throw std::logic_error("bounds mode over ranks: a value asked of a node not held");
        answer[r].field(nxt.value[local]);
      }
    const std::vector<ranks::Bytes> answers = all_to_all(answer);
    std::vector<ByteReader> at;
    for (int r = 0; r < R_; ++r) at.emplace_back(answers[r], "bounds mode over ranks: the values");
    values_.resize(edges);
    for (std::size_t e = 0; e < edges; ++e) values_[e] = at[from[e]].take<double>();
  }
  double child_value(int, std::size_t e) const { return values_[e]; }

  // Items at level t's nodes by global index, moved to the ranks that hold them; this rank's as
  // (local index, payload), in the order the ranks sent them.
  RoutedItems route(int t, const RouteItems& items) {
    const std::vector<std::uint64_t>& first = first_[t];
    std::vector<ByteWriter> out(R_);
    for (const auto& [node, payload] : items) {
      const int r = owner_at(first, node);
      out[r].field(static_cast<std::uint64_t>(node - first[r]));
      out[r].field(static_cast<std::uint32_t>(payload.size()));
      for (int v : payload) out[r].field(static_cast<std::int32_t>(v));
    }
    RoutedItems mine;
    for (const ranks::Bytes& b : all_to_all(out))
      for (ByteReader p(b, "bounds mode over ranks: a walk"); !p.done();) {
        const auto local = p.take<std::uint64_t>();
        std::vector<int> payload(p.take<std::uint32_t>());
        for (int& v : payload) v = p.take<std::int32_t>();
        mine.emplace_back(static_cast<std::size_t>(local), std::move(payload));
      }
    return mine;
  }

  // The number of distinct keys over all ranks (this rank's in `keys`, consumed): each key
  // counted by its owner.
  std::uint64_t distinct(std::vector<std::uint64_t>& keys) {
    std::vector<ByteWriter> out(R_);
    for (std::uint64_t k : keys) out[owner_of(k)].field(k);
    std::vector<std::uint64_t>().swap(keys);
    for (const ranks::Bytes& b : all_to_all(out))
      for (ByteReader p(b, "bounds mode over ranks: the keys"); !p.done();) keys.push_back(p.take<std::uint64_t>());
    return ranks::sum(channel_, LocalExchange<Induction>::count_distinct(keys));
  }
  std::uint64_t total_leaves(std::uint64_t leaves) const { return ranks::sum(channel_, leaves); }
  // rank 0's value, on every rank
  double root_value(double value) const {
    ByteWriter mine;
    if (me_ == 0) mine.field(value);
    ranks::broadcast(channel_, mine.bytes());
    return ByteReader(mine.bytes(), "bounds mode over ranks: the root's value").take<double>();
  }

  // Bytes the ranks sent each other per step, all ranks together.
  const std::vector<std::uint64_t>& exchanged() const { return exchanged_; }

 private:
  // A child's key at its owner, and whence it came: the parent's rank, the edge's position
  // there, its arrival among that rank's.
  struct Arrival {
    std::uint64_t hash;
    std::uint32_t q, src, pos, nth;
  };
  static constexpr std::size_t kBatchBytes = std::size_t{64} << 20;       // children sent per exchange, per rank
  static constexpr std::size_t kMembersPerRound = std::size_t{1} << 14;  // vectors fetched per round, per rank

  // the rank that owns a merge key's hash: its bucket's, buckets split into R_ contiguous runs, so
  // that the ranks' nodes in rank order are in hash order and each rank holds whole buckets
  int owner_of(std::uint64_t h) const { return static_cast<int>(((h >> (64 - kBucketBits)) * static_cast<std::uint64_t>(R_)) >> kBucketBits); }
  // the rank holding global node `node` of a level whose ranks start at `first`
  int owner_at(const std::vector<std::uint64_t>& first, std::uint64_t node) const {
    return static_cast<int>(std::upper_bound(first.begin(), first.end(), node) - first.begin()) - 1;
  }
  std::vector<ranks::Bytes> all_to_all(std::vector<ByteWriter>& out) const {
    std::vector<ranks::Bytes> send(out.size());
    for (std::size_t r = 0; r < out.size(); ++r) send[r] = std::move(out[r].bytes());
    return ranks::all_to_all(channel_, send);
  }

  Induction& in_;
  int channel_, R_, me_;
  std::vector<std::vector<std::uint64_t>> first_;  // [t][r] rank r's first node at level t, [t][R] the level's
  std::vector<std::uint64_t> exchanged_;           // bytes sent per step, all ranks
  std::uint64_t sent_before_ = 0;
  std::vector<std::uint32_t> dest_, parent_;  // per edge of the level being built: the child's owner, the parent node
  std::vector<Arrival> arrivals_;
  std::vector<std::vector<std::uint32_t>> node_of_;  // per parent rank, per arrival: the node
  std::vector<ranks::Bytes> answers_;                // this round's members
  std::vector<ByteReader> at_;                       // and where each rank's are read
  std::vector<std::uint16_t> index_;                 // a member's entries (scratch)
  std::vector<double> values_;                       // backward: the edges' children's values
};

}  // namespace apx::engine

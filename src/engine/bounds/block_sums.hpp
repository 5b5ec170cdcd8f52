// Bounds mode's long sums (the gradient's, the Hessian's, the posteriors'), the same for every
// split of their terms. Directed rounding makes every addition's error one-sided, so a long sum
// drifts: terms go into an extended-precision block, and the block into an exact total
// (exact_sums.hpp) every 4096 nodes and whenever the nodes pass into another unit, a level's hash
// bucket (kBuckets): MPI ranks own whole buckets, so no block straddles two ranks, and the
// blocks, hence the totals, are the same for every number of ranks. The totals are rounded
// once, in the pass's direction.
// Internal to src/engine/bounds/.
#pragma once
#include <cmath>
#include <cstdint>
#include <stdexcept>
#include <vector>

#include "apx/common/bytes.hpp"
#include "apx/runtime/ranks.hpp"
#include "exact_sums.hpp"

namespace apx::engine {

constexpr int kBucketBits = 6;
constexpr std::uint64_t kBuckets = std::uint64_t{1} << kBucketBits;
// the unit of a node of level t with merge-key hash h (the root: 0)
inline std::uint64_t node_unit(int t, std::uint64_t h) { return static_cast<std::uint64_t>(t) * kBuckets + (h >> (64 - kBucketBits)); }

struct BlockSums {
  std::vector<long double> block;
  ExactSums total;
  std::uint64_t nodes = 0, unit = 0;  // nodes so far in the unit
  void resize(std::size_t n) {
    block.assign(n, 0.0L);
    total.resize(n);
    nodes = unit = 0;
  }
  std::size_t size() const { return block.size(); }
  void add(std::size_t i, double v) { block[i] += static_cast<long double>(v); }
  void enter(std::uint64_t u) {  // the next node's unit
    if (u == unit) return;
    flush();
    unit = u;
    nodes = 0;
  }
  void end_node() {
    if (++nodes % 4096 == 0) flush();
  }
  void flush() {
    for (std::size_t i = 0; i < block.size(); ++i)
      if (block[i] != 0) {
        total.add(i, block[i]);
        block[i] = 0;
      }
  }
  // a checkpoint's copy, bit for bit (the block's long doubles too); a restored one fits when
  // it has the size it was made with
  template <class Stream>
  void fields(Stream& s) {
    std::vector<std::uint64_t> words;
    if constexpr (!Stream::reading) words = total.packed();
    s.field(block), s.field(words), s.field(nodes), s.field(unit);
    if constexpr (Stream::reading) restored_ = total.unpack(words, block.size());
  }
  bool fits(std::size_t n) const {
    if (!restored_ || block.size() != n || total.size() != n) return false;
    for (long double b : block)
      if (!std::isfinite(b)) return false;  // a damaged file's NaN would poison the exact total
    return true;
  }
  // Each total, over all ranks (collective on the channel), rounded with the FPU's direction;
  // over_ranks: each rank holds a share of the terms (a spread induction), else all of them.
  std::vector<double> sums(int channel, bool over_ranks) {
    flush();
    if (!over_ranks) return total.rounded();
    ByteWriter mine;
    mine.field(total.packed());
    ByteWriter result;
    const std::vector<ranks::Bytes> all = ranks::gather(channel, mine.bytes());
    if (ranks::rank() == 0) {
      ExactSums sum;
      sum.resize(size());
      for (const ranks::Bytes& b : all) {  // in rank order (exact: any order would do)
        ByteReader in(b, "bounds mode over ranks: the sums");
        ExactSums part;
        if (!part.unpack(in.take<std::vector<std::uint64_t>>(), size()))
          throw std::logic_error("bounds mode over ranks: a rank's sums do not fit");
        sum.add(part);
      }
      result.field(sum.rounded());
    }
    ranks::broadcast(channel, result.bytes());
    return ByteReader(result.bytes(), "bounds mode over ranks: the sums").take<std::vector<double>>();
  }

 private:
  bool restored_ = true;
};

}  // namespace apx::engine

// Bounds mode's level store: the beliefs of every step a pass keeps, and their per-level
// checkpoint (LevelCheckpoint, run_control.hpp), written after each level into the pass's file
// (level_file.hpp) and restored by --resume only when every array fits the others.
// Internal to src/engine/bounds/.
#pragma once
#include <cstdint>
#include <cstdio>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include "apx/engine/bounds.hpp"
#include "level_file.hpp"

namespace apx::engine {

// The beliefs of one step: node n's entries, its children's edges, values and choices.
struct BeliefLevel {
  std::vector<std::uint64_t> start;  // node n's entries: [start[n], start[n + 1])
  std::vector<std::uint16_t> idx;    // j * N + x
  std::vector<double> val;
  std::vector<std::uint64_t> edge_start;  // node n's children: [edge_start[n], edge_start[n + 1]), in (a, o) order
  std::vector<std::uint16_t> edge_ao;
  std::vector<std::uint32_t> edge_child;
  std::vector<double> edge_scale;  // c with c g_child bounding the child's vector
  std::vector<double> value;
  std::vector<std::uint8_t> choice;
  std::vector<std::uint32_t> q;  // memory state (0 for the optimum)
  std::size_t count = 0;
  std::size_t n() const { return count; }
  // a checkpoint's copy (LevelFileWriter or LevelFileReader)
  template <class Stream>
  void fields(Stream& s) {
    s.field(count), s.field(start), s.field(idx), s.field(val), s.field(q);
    s.field(edge_start), s.field(edge_ao), s.field(edge_child), s.field(edge_scale);
    s.field(value), s.field(choice);
  }
};

// Whether `start` holds the offsets of n nodes into an array of `size`: n + 1 of them, from 0 to
// size, in order (a restored checkpoint's levels and masses).
inline bool offsets_fit(const std::vector<std::uint64_t>& start, std::size_t n, std::size_t size) {
  if (start.size() != n + 1 || start[0] != 0 || start[n] != size) return false;
  for (std::size_t k = 0; k < n; ++k)
    if (start[k] > start[k + 1]) return false;
  return true;
}

// Whether every entry of v is a number in [lo, hi] (NaN fails too): a restored checkpoint's
// values, since a damaged one could hold NaN, an infinity or a negative mass, and the bounds on
// logarithms (numbers/directed.hpp) hold for finite positive arguments only.
template <class T>
bool values_within(const std::vector<T>& v, double lo, double hi) {
  for (T x : v)
    if (!(x >= lo && x <= hi)) return false;
  return true;
}
inline constexpr double kAnyFinite = std::numeric_limits<double>::max();

// What a pass's levels are made of: the checkpoint header's shape and the indices' ranges.
struct LevelShape {
  int horizon = 0, merge_bits = 0, states = 0, initial = 0, actions = 0, observations = 0;
  int pairs() const { return states * initial; }  // belief entries (s0, s)
  int action_observations() const { return actions * observations; }
};

// The counts a checkpoint records beside the levels.
struct LevelCounts {
  std::vector<std::uint64_t> nodes_per_step;
  std::uint64_t leaves = 0;
  std::vector<double> level_seconds;  // each level's build time (a resumed run's projection)
};

class LevelStore {
 public:
  std::vector<BeliefLevel> levels;

  LevelStore(const LevelCheckpoint& c, const char* pass, const LevelShape& shape) : c_(c), pass_(pass), shape_(shape) {}

  // After level `built`: every level so far (the parents' edges, the newest level's vectors),
  // the counts and the rule's state (Rule::signature(), fields(stream)).
  template <class Rule>
  void save(int built, const LevelCounts& counts, Rule& rule) {
    LevelFileWriter w(file(), header(rule.signature()));
    w.field(built), w.field(counts.nodes_per_step), w.field(counts.leaves), w.field(counts.level_seconds);
    for (int t = 0; t <= built; ++t) levels[t].fields(w);
    rule.fields(w);
    w.commit();
    if (c_.on_saved) c_.on_saved(pass_, built, shape_.horizon - 1);
  }

  // The level to build next: 0 without --resume (the pass's old file removed) or without a
  // file, else the one after the level its file records, with that state restored. A file
  // whose arrays do not fit together (damaged past its checksum) is refused before use
  // (Rule::state_fits(built), memory_states(), keeps_vectors()).
  template <class Rule>
  int resume(LevelCounts& counts, Rule& rule) {
    if (!c_.resume) {
      std::remove(file().c_str());
      return 0;
    }
    LevelFileReader r(file());
    if (!r.exists()) return 0;
    r.expect(header(rule.signature()), "inputs or options");
    int built = 0;
    r.field(built);
    if (built < 1 || built > shape_.horizon - 1) r.damaged("its level is out of range");
    r.field(counts.nodes_per_step), r.field(counts.leaves), r.field(counts.level_seconds);
    if (counts.nodes_per_step.size() != static_cast<std::size_t>(built) + 1 ||
        counts.level_seconds.size() != static_cast<std::size_t>(built))
      r.damaged("its counts do not match its level");
    levels.assign(levels.size(), BeliefLevel());
    for (int t = 0; t <= built; ++t) levels[t].fields(r);
    rule.fields(r);
    r.finish();
    for (int t = 0; t <= built; ++t)
      if (!fits(t, built, rule.memory_states(), rule.keeps_vectors()))
        r.damaged("level " + std::to_string(t) + "'s arrays do not fit together");
    if (!rule.state_fits(built)) r.damaged("the rule's state does not fit its levels");
    return built;
  }

 private:
  const LevelCheckpoint& c_;
  const char* pass_;
  LevelShape shape_;

  std::string file() const { return c_.file + "." + pass_; }
  std::string header(const std::string& signature) const {
    std::ostringstream h;
    h << "tag " << c_.tag << ", " << pass_ << " pass, horizon " << shape_.horizon << ", merge bits " << shape_.merge_bits << ", "
      << shape_.states << " states, " << shape_.initial << " initial, " << shape_.actions << " actions, "
      << shape_.observations << " observations, " << signature;
    return h.str();
  }

  // Whether level t of a restored state is one the induction can go on from: offsets in order
  // and in range, indices within the belief pairs, actions, observations, memory states and the
  // next level; the parents' edges, and the newest level's vectors (values, if it is the last).
  bool fits(int t, int built, std::uint32_t memory_states, bool keeps_vectors) const {
    const BeliefLevel& L = levels[t];
    const std::size_t n = L.count;
    if (L.q.size() != n) return false;
    for (std::uint32_t q : L.q)
      if (q >= memory_states) return false;
    const bool last = built == shape_.horizon - 1;
    if (t == built ? !last || keeps_vectors : keeps_vectors) {  // else released (or streamed)
      if (!offsets_fit(L.start, n, L.idx.size()) || L.val.size() != L.idx.size()) return false;
      if (!values_within(L.val, 0.0, 2.0)) return false;  // g = f / sum f, rounded outward
      for (std::uint16_t i : L.idx)
        if (i >= shape_.pairs()) return false;
    }
    if (t < built) {
      const std::size_t e = L.edge_ao.size();
      if (!offsets_fit(L.edge_start, n, e) || L.edge_child.size() != e || L.edge_scale.size() != e) return false;
      if (!values_within(L.edge_scale, 0.0, 2.0 * shape_.pairs())) return false;  // sum f <= sum g
      for (std::size_t k = 0; k < e; ++k)
        if (L.edge_ao[k] >= shape_.action_observations() || L.edge_child[k] >= levels[t + 1].count) return false;
    } else if (!L.edge_start.empty() || !L.edge_ao.empty()) {
      return false;
    }
    const std::size_t values = t == built && last ? n : 0;
    if (L.value.size() != values || L.choice.size() != values) return false;
    if (!values_within(L.value, -kAnyFinite, kAnyFinite)) return false;
    for (std::uint8_t c : L.choice)
      if (c >= shape_.actions) return false;
    return true;
  }
};

}  // namespace apx::engine

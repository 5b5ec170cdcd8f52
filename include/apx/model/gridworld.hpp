// The paper's grid world (Section VI; ../shared/paper/gridworld.md) as an HMM with controllable
// emissions: the hidden state is the robot's cell, the robot follows a softmax policy from value
// iteration, and the observer queries one of several sensors per step.
#pragma once
#include <nlohmann/json_fwd.hpp>
#include <string>
#include <utility>
#include <vector>

#include "apx/model/model.hpp"

namespace apx {

struct Cell {
  int i = 0, j = 0;
  bool operator==(const Cell& o) const { return i == o.i && j == o.j; }
  bool operator<(const Cell& o) const { return i != o.i ? i < o.i : j < o.j; }
};

// Every option of `apx gridworld`; the defaults are the paper's instance.
struct GridWorldSpec {
  int rows = 6, cols = 6;
  std::vector<Cell> obstacles{{2, 1}, {5, 1}, {0, 2}, {3, 3}};
  // start cells with their prior, in type order (type 1, 2, ...)
  std::vector<std::pair<Cell, Rational>> starts{{{3, 0}, Rational(1, 10)}, {{0, 3}, Rational(2, 5)}, {{5, 2}, Rational(1, 2)}};
  std::vector<Cell> goals{{0, 5}, {5, 5}};
  // sensor k covers sensors[k-1]
  std::vector<std::vector<Cell>> sensors{{{1, 3}, {1, 4}, {2, 3}, {2, 4}},
                                         {{4, 3}, {4, 4}, {5, 3}, {5, 4}},
                                         {{3, 1}, {3, 2}, {4, 1}, {4, 2}},
                                         {{1, 5}, {2, 5}, {3, 5}, {4, 5}},
                                         {{0, 1}, {1, 1}, {1, 2}, {2, 2}}};
  Rational slip = Rational(1, 10);        // to each perpendicular neighbour
  Rational detection = Rational(9, 10);   // P(k | robot in sensor k's coverage, query k)
  double temperature = 0.01;              // of the robot's softmax
  double discount = 0.8;
  double stop = 0.01;                     // sweeps stop when max_s (V_new - V_old) <= stop
  // The in-place sweep order; empty: the paper's order for the paper's layout, row-major otherwise.
  std::vector<Cell> sweep_order;
  // Which Q values the robot's softmax uses. kFinalV is the published code's `softmax_policy`:
  // after value iteration has returned V, Q(s,a) = sum_{s'} P(s'|s,a) (R(s) + discount V(s')) is
  // recomputed for every state and action, the logits are log(exp(Q/tau) / exp(V/tau)), and
  // their softmax is normalised per state. kLastSweep (NOT the paper's model) reuses the Q met in
  // the last in-place sweep, computed with a partly updated V: exp((Q - V)/tau), normalised.
  enum class SoftmaxQ { kFinalV, kLastSweep };
  SoftmaxQ softmax_q = SoftmaxQ::kFinalV;
  // Not the paper's model: the start cell is drawn uniformly from `starts` (prior 1/n each; the
  // priors given there are replaced), as the published sampler draws it.
  bool uniform_start = false;
  // Not the paper's model: the robot's move from s_t follows the action it drew at s_{t-1} (at
  // s_0 for the first move), a one-step lag. The hidden state is then the pair (s_t, s_{t-1}).
  bool robot_lag = false;
};

// The paper's sweep order of the published code (gridworld.md).
std::vector<Cell> paper_sweep_order();

struct GridWorld {
  Model model;
  std::vector<Cell> cells;                          // state index -> cell: starts in type order, then row-major
  std::vector<std::vector<double>> robot_policy;    // [s][a], doubles (uncertified)
  std::vector<std::vector<double>> chain_double;    // P(s'|s) in doubles, before exact renormalisation
  int sweeps = 0;                                   // value-iteration sweeps until the stopping rule
  std::vector<std::vector<std::vector<std::pair<int, double>>>> moves;  // [s][a]: P(s' | s, a), doubles
};

// Robot moves, in the code's order: (1,0), (-1,0), (0,1), (0,-1), stay.
constexpr int kRobotActions = 5;
Cell robot_move(int a);

// Builds the model. Value iteration and the softmax run in doubles as the published code does
// (spec.softmax_q says which Q the softmax uses);
// the chain P(s'|s) = sum_a pi(a|s) P(s'|s,a) is computed in doubles, each entry taken as the
// exact rational value of its double, and every row divided exactly by its (exact) sum, so that
// rows sum to exactly 1. Emissions and the prior are exact. Throws InputError on a bad spec.
GridWorld build_gridworld(const GridWorldSpec& spec);

// The `apx-model/1` object, with the generator's options and rule in "metadata".
nlohmann::json gridworld_json(const GridWorld& g, const GridWorldSpec& spec);

// "(i,j)"
std::string cell_name(const Cell& c);

// "final-v" or "last-sweep" (the --softmax-q names), and back (an InputError naming {softmax_q}
// for any other name).
std::string softmax_q_name(GridWorldSpec::SoftmaxQ q);
GridWorldSpec::SoftmaxQ softmax_q_of(const std::string& name);

}  // namespace apx

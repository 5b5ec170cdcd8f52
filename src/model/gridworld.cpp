// The paper's grid world: value iteration and softmax in doubles (as the published code), the
// chain made exact by an explicit rule, emissions exact.
#include "apx/model/gridworld.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <nlohmann/json.hpp>
#include <functional>
#include <set>

#include "apx/common/error.hpp"

namespace apx {

std::string cell_name(const Cell& c) { return "(" + std::to_string(c.i) + "," + std::to_string(c.j) + ")"; }

std::string softmax_q_name(GridWorldSpec::SoftmaxQ q) { return q == GridWorldSpec::SoftmaxQ::kFinalV ? "final-v" : "last-sweep"; }

GridWorldSpec::SoftmaxQ softmax_q_of(const std::string& name) {
  if (name == "final-v") return GridWorldSpec::SoftmaxQ::kFinalV;
  if (name == "last-sweep") return GridWorldSpec::SoftmaxQ::kLastSweep;
  throw InputError("", "{softmax_q}", "unknown \"" + excerpt(name) + "\"", "use final-v (the published code) or last-sweep");
}

std::vector<Cell> paper_sweep_order() {
  return {{4, 0}, {3, 4}, {4, 3}, {3, 1}, {5, 4}, {0, 5}, {2, 2}, {1, 0}, {2, 5}, {1, 3}, {4, 2},
          {3, 0}, {4, 5}, {5, 0}, {5, 3}, {0, 1}, {2, 4}, {1, 2}, {0, 4}, {1, 5}, {3, 2}, {4, 1},
          {3, 5}, {5, 2}, {4, 4}, {5, 5}, {0, 0}, {1, 1}, {0, 3}, {2, 0}, {1, 4}, {2, 3}};
}

Cell robot_move(int a) {
  static const Cell kMoves[kRobotActions] = {{1, 0}, {-1, 0}, {0, 1}, {0, -1}, {0, 0}};
  return kMoves[a];
}

namespace {
[[noreturn]] void bad(const std::string& option, const std::string& what, const std::string& fix) {
  throw InputError("", option, what, fix);
}

struct Layout {
  int rows, cols;
  std::map<Cell, int> index;  // free cell -> state
  std::vector<Cell> cells;
  bool free(const Cell& c) const { return index.count(c) != 0; }
};

void check_inside(const GridWorldSpec& s, const Cell& c, const std::string& option) {
  if (c.i < 0 || c.j < 0 || c.i >= s.rows || c.j >= s.cols)
    bad(option, "cell " + cell_name(c) + " is outside the " + std::to_string(s.rows) + " x " + std::to_string(s.cols) + " grid",
        "use 0 <= i < rows and 0 <= j < cols");
}

// P(s' | s, a) in doubles, as (target state, probability) pairs; blocked mass stays.
std::vector<std::pair<int, double>> move_distribution(const Layout& L, int s, int a, double slip) {
  const Cell c = L.cells[s], m = robot_move(a);
  std::vector<std::pair<int, double>> out;
  auto add = [&](Cell d, double p) {
    Cell t{c.i + d.i, c.j + d.j};
    out.emplace_back(L.free(t) ? L.index.at(t) : s, p);
  };
  if (m.i == 0 && m.j == 0) {
    out.emplace_back(s, 1.0);
    return out;
  }
  add(m, 1.0 - 2.0 * slip);
  if (m.i != 0) {
    add({0, 1}, slip);
    add({0, -1}, slip);
  } else {
    add({1, 0}, slip);
    add({-1, 0}, slip);
  }
  return out;
}
}  // namespace

namespace {
// The rule for the robot's irrational chain: each entry is the exact value of its double, and
// the row is divided exactly by its exact sum.
void make_row_exact(std::vector<Rational>& row) {
  Rational sum = 0;
  for (const auto& x : row) sum += x;
  for (auto& x : row) x /= sum;
}

// The pair chain (s_t, s_{t-1}) -> (s_{t+1}, s_t) with P = sum_a pi(a | s_{t-1}) P(s_{t+1} | s_t, a),
// over the pairs reachable from (s0, s0); the same exactness rule as the plain chain.
Model lagged_model(const GridWorld& g) {
  const Model& base = g.model;
  std::map<std::pair<int, int>, int> index;
  std::vector<std::pair<int, int>> pairs;
  for (int s : base.initial_support) {
    index[{s, s}] = static_cast<int>(pairs.size());
    pairs.push_back({s, s});
  }
  std::vector<std::map<int, double>> rows;
  for (std::size_t i = 0; i < pairs.size(); ++i) {
    auto [s, prev] = pairs[i];
    std::map<int, double> row;
    for (int a = 0; a < kRobotActions; ++a)
      for (const auto& [t, p] : g.moves[s][a]) {
        auto key = std::make_pair(t, s);
        auto it = index.find(key);
        if (it == index.end()) {
          it = index.emplace(key, static_cast<int>(pairs.size())).first;
          pairs.push_back(key);
        }
        row[it->second] += g.robot_policy[prev][a] * p;
      }
    rows.push_back(row);
  }
  Model m;
  m.name = "grid world, robot acting on the previous state (not the paper's model)";
  m.observations = base.observations;
  m.actions = base.actions;
  const int N = static_cast<int>(pairs.size());
  for (auto [s, prev] : pairs) m.states.push_back(base.states[s] + "<-" + base.states[prev]);
  m.initial.assign(N, Rational(0));
  for (std::size_t j = 0; j < base.initial_support.size(); ++j) m.initial[j] = base.initial[base.initial_support[j]];
  for (int i = 0; i < N; ++i)
    if (m.initial[i] != 0) m.initial_support.push_back(i);
  m.transition.assign(N, std::vector<Rational>(N, Rational(0)));
  for (int i = 0; i < N; ++i) {
    for (const auto& [t, p] : rows[i]) m.transition[i][t] = Rational(p);
    make_row_exact(m.transition[i]);
  }
  for (auto [s, prev] : pairs) m.emission.push_back(base.emission[s]);
  return m;
}
}  // namespace

namespace {
// The layout (states: the start cells in type order, so S_0 lists the types in order, then the
// other free cells row-major), with every option checked.
Layout checked_layout(const GridWorldSpec& spec, std::set<Cell>& obstacles) {
  if (spec.rows < 1 || spec.cols < 1 || static_cast<long long>(spec.rows) * spec.cols > 10000)
    bad("{rows}/{cols}", "the grid must have between 1 and 10000 cells", "use a smaller grid");
  for (const auto& c : spec.obstacles) {
    check_inside(spec, c, "{obstacles}");
    obstacles.insert(c);
  }
  Layout L{spec.rows, spec.cols, {}, {}};
  auto add_cell = [&](const Cell& c) {
    if (obstacles.count(c) || L.index.count(c)) return;
    L.index[c] = static_cast<int>(L.cells.size());
    L.cells.push_back(c);
  };
  for (const auto& st : spec.starts)
    if (st.first.i >= 0 && st.first.j >= 0 && st.first.i < spec.rows && st.first.j < spec.cols) add_cell(st.first);
  for (int i = 0; i < spec.rows; ++i)
    for (int j = 0; j < spec.cols; ++j) add_cell({i, j});
  if (L.cells.empty()) bad("{obstacles}", "every cell is an obstacle", "leave at least one cell free");
  auto require_free = [&](const Cell& c, const std::string& option) {
    check_inside(spec, c, option);
    if (!L.free(c)) bad(option, "cell " + cell_name(c) + " is an obstacle", "move it or remove the obstacle");
  };
  if (spec.starts.empty()) bad("{starts}", "no start cell", "give at least one, e.g. {starts} \"3,0:1\"");
  Rational prior_sum = 0;
  std::set<Cell> seen;
  for (const auto& [c, p] : spec.starts) {
    require_free(c, "{starts}");
    if (!seen.insert(c).second) bad("{starts}", "cell " + cell_name(c) + " is listed twice", "list each start cell once");
    if (p <= 0) bad("{starts}", "the prior of " + cell_name(c) + " is " + p.str() + ", not positive", "give each start a positive prior");
    prior_sum += p;
  }
  if (prior_sum != 1) bad("{starts}", "the priors sum to " + prior_sum.str() + ", not exactly 1", "make them sum to 1");
  for (const auto& c : spec.goals) require_free(c, "{goals}");
  if (spec.sensors.empty()) bad("{sensor}", "no sensor", "give at least one {sensor}");
  for (const auto& cov : spec.sensors)
    for (const auto& c : cov) require_free(c, "{sensor}");
  if (spec.slip < 0 || spec.slip > Rational(1, 2)) bad("{slip}", "must be in [0, 1/2]", "use e.g. 1/10");
  if (spec.detection < 0 || spec.detection > 1) bad("{detection}", "must be in [0, 1]", "use e.g. 9/10");
  if (!(spec.temperature > 0) || !std::isfinite(spec.temperature)) bad("{temperature}", "must be positive", "use e.g. 0.01");
  if (!(spec.discount >= 0 && spec.discount < 1)) bad("{discount}", "must be in [0, 1)", "use e.g. 0.8");
  if (!(spec.stop > 0) || !std::isfinite(spec.stop)) bad("{stop}", "must be positive", "use e.g. 0.01");

  return L;
}

// The value iteration's sweep order as state indices: the spec's, the published code's on the
// paper's grid, else row-major.
std::vector<int> sweep_indices(const GridWorldSpec& spec, const Layout& L, const std::set<Cell>& obstacles) {
  auto require_free = [&](const Cell& c, const std::string& option) {
    check_inside(spec, c, option);
    if (!L.free(c)) bad(option, "cell " + cell_name(c) + " is an obstacle", "move it or remove the obstacle");
  };
  std::vector<int> order;
  std::vector<Cell> sweep = spec.sweep_order;
  if (sweep.empty()) {
    GridWorldSpec paper;
    const bool is_paper = spec.rows == paper.rows && spec.cols == paper.cols && obstacles == std::set<Cell>(paper.obstacles.begin(), paper.obstacles.end());
    if (is_paper) {
      sweep = paper_sweep_order();
    } else {
      for (int i = 0; i < spec.rows; ++i)
        for (int j = 0; j < spec.cols; ++j)
          if (L.free({i, j})) sweep.push_back({i, j});
    }
  }
  {
    std::set<Cell> in_order;
    for (const auto& c : sweep) {
      require_free(c, "{sweep_order}");
      if (!in_order.insert(c).second) bad("{sweep_order}", "cell " + cell_name(c) + " is listed twice", "list each free cell once");
      order.push_back(L.index.at(c));
    }
    if (order.size() != L.cells.size())
      bad("{sweep_order}", "lists " + std::to_string(order.size()) + " of the " + std::to_string(L.cells.size()) + " free cells",
          "list every free cell once");
  }

  return order;
}

// The robot's softmax policy from the value iteration's V and Q (the published code's order of
// operations by default).
void robot_softmax(const GridWorldSpec& spec, const Layout& L, const std::vector<double>& V,
                   const std::vector<std::vector<double>>& Q, const std::function<double(int, int)>& q_value, GridWorld& g) {
  const int N = static_cast<int>(L.cells.size());
  g.robot_policy.assign(N, std::vector<double>(kRobotActions, 0.0));
  if (spec.softmax_q == GridWorldSpec::SoftmaxQ::kFinalV) {
    // The published code's order of operations: Q from the returned V, logits
    // log(exp(Q/tau) / exp(V/tau)), then their softmax. Where exp overflows doubles the published
    // code gives NaN; refuse rather than change the formula.
    for (int s = 0; s < N; ++s) {
      const double ev = std::exp(V[s] / spec.temperature);
      double z = 0;
      for (int a = 0; a < kRobotActions; ++a) {
        const double eq = std::exp(q_value(s, a) / spec.temperature);
        if (!std::isfinite(eq) || !std::isfinite(ev) || ev == 0)
          bad("{temperature}", "exp(Q/temperature) or exp(V/temperature) is not a finite positive double at cell " +
                                   cell_name(L.cells[s]) + ", as in the published code's softmax",
              "raise {temperature} (Q/temperature must stay below about 709)");
        z += g.robot_policy[s][a] = std::exp(std::log(eq / ev));
      }
      if (!(z > 0) || !std::isfinite(z))
        bad("{temperature}", "the robot's softmax at cell " + cell_name(L.cells[s]) + " has no positive weight",
            "raise {temperature}");
      for (int a = 0; a < kRobotActions; ++a) g.robot_policy[s][a] /= z;
    }
  } else {
    for (int s = 0; s < N; ++s) {
      double z = 0;
      for (int a = 0; a < kRobotActions; ++a) z += g.robot_policy[s][a] = std::exp((Q[s][a] - V[s]) / spec.temperature);
      for (int a = 0; a < kRobotActions; ++a) g.robot_policy[s][a] /= z;
    }
  }
}

// The HMM: the chain under the robot's policy (exact values of its doubles, rows divided by
// their exact sums), the sensors' emissions, the prior.
void hmm_of(const GridWorldSpec& spec, const Layout& L, const std::vector<std::vector<std::vector<std::pair<int, double>>>>& P,
            GridWorld& g) {
  const int N = static_cast<int>(L.cells.size());
  g.chain_double.assign(N, std::vector<double>(N, 0.0));
  for (int s = 0; s < N; ++s)
    for (int a = 0; a < kRobotActions; ++a)
      for (const auto& [t, p] : P[s][a]) g.chain_double[s][t] += g.robot_policy[s][a] * p;

  Model& m = g.model;
  m.name = "grid world";
  g.cells = L.cells;
  for (const auto& c : L.cells) m.states.push_back(cell_name(c));
  const int K = static_cast<int>(spec.sensors.size());
  for (int k = 1; k <= K; ++k) {
    m.observations.push_back(std::to_string(k));
    m.actions.push_back(std::to_string(k));
  }
  m.observations.push_back("n");
  m.initial.assign(N, Rational(0));
  for (const auto& [c, p] : spec.starts)
    m.initial[L.index.at(c)] = spec.uniform_start ? Rational(1, static_cast<long>(spec.starts.size())) : p;
  for (int s = 0; s < N; ++s)
    if (m.initial[s] != 0) m.initial_support.push_back(s);
  // The exact chain: each double's exact value, the row divided by its exact sum.
  m.transition.assign(N, std::vector<Rational>(N, Rational(0)));
  for (int s = 0; s < N; ++s) {
    for (int t = 0; t < N; ++t) m.transition[s][t] = Rational(g.chain_double[s][t]);
    make_row_exact(m.transition[s]);
  }
  m.emission.assign(N, std::vector<std::vector<Rational>>(K, std::vector<Rational>(K + 1, Rational(0))));
  for (int s = 0; s < N; ++s)
    for (int k = 0; k < K; ++k) {
      const auto& cov = spec.sensors[k];
      if (std::find(cov.begin(), cov.end(), L.cells[s]) != cov.end()) {
        m.emission[s][k][k] = spec.detection;
        m.emission[s][k][K] = 1 - spec.detection;
      } else {
        m.emission[s][k][K] = 1;
      }
    }
}
}  // namespace

GridWorld build_gridworld(const GridWorldSpec& spec) {
  std::set<Cell> obstacles;
  const Layout L = checked_layout(spec, obstacles);
  const std::vector<int> order = sweep_indices(spec, L, obstacles);
  const int N = static_cast<int>(L.cells.size());
  const double slip = spec.slip.convert_to<double>();
  std::vector<std::vector<std::vector<std::pair<int, double>>>> P(N);
  for (int s = 0; s < N; ++s)
    for (int a = 0; a < kRobotActions; ++a) P[s].push_back(move_distribution(L, s, a, slip));
  std::vector<double> R(N, 0.0);
  for (const auto& g : spec.goals) R[L.index.at(g)] = 1.0;

  // Value iteration, in place, in the sweep order, with the signed stopping rule.
  GridWorld g;
  std::vector<double> V(N, 0.0);
  std::vector<std::vector<double>> Q(N, std::vector<double>(kRobotActions, 0.0));  // as met in the sweep
  auto q_value = [&](int s, int a) {
    double q = 0;
    for (const auto& [t, p] : P[s][a]) q += p * (R[s] + spec.discount * V[t]);
    return q;
  };
  constexpr int kMaxSweeps = 1000000;
  for (;;) {
    if (++g.sweeps > kMaxSweeps) bad("{stop}", "value iteration did not stop within 1e6 sweeps", "raise {stop} or lower {discount}");
    double increase = -INFINITY;
    for (int s : order) {
      double best = -INFINITY;
      for (int a = 0; a < kRobotActions; ++a) best = std::max(best, Q[s][a] = q_value(s, a));
      increase = std::max(increase, best - V[s]);
      V[s] = best;
    }
    if (increase <= spec.stop) break;
  }
  robot_softmax(spec, L, V, Q, q_value, g);
  hmm_of(spec, L, P, g);
  g.moves = P;
  if (spec.robot_lag) g.model = lagged_model(g);
  return g;
}

nlohmann::json gridworld_json(const GridWorld& g, const GridWorldSpec& spec) {
  nlohmann::json j = model_to_json(g.model);
  auto cells = [](const std::vector<Cell>& v) {
    nlohmann::json a = nlohmann::json::array();
    for (const auto& c : v) a.push_back(cell_name(c));
    return a;
  };
  nlohmann::json starts = nlohmann::json::array();
  for (const auto& [c, p] : spec.starts) starts.push_back({{"cell", cell_name(c)}, {"prior", p.str()}});
  nlohmann::json sensors = nlohmann::json::array();
  for (const auto& s : spec.sensors) sensors.push_back(cells(s));
  nlohmann::json robot = nlohmann::json::object();
  for (std::size_t s = 0; s < g.cells.size(); ++s)
    for (int a = 0; a < kRobotActions; ++a) {
      char buf[40];
      std::snprintf(buf, sizeof buf, "%.17g", g.robot_policy[s][a]);
      robot[cell_name(g.cells[s])][cell_name(robot_move(a))] = buf;
    }
  const bool final_v = spec.softmax_q == GridWorldSpec::SoftmaxQ::kFinalV;
  j["description"] =
      std::string("the grid world of the paper's Section VI, generated by apx gridworld. The robot's softmax policy is "
                  "computed in doubles, ") +
      (final_v ? "as the published code's softmax_policy does: Q recomputed from the final V of value iteration, logits "
                 "log(exp(Q/tau) / exp(V/tau)), their softmax per state"
               : "from the Q values of the last in-place sweep of value iteration (NOT the published code's rule)") +
      "; each entry of the chain P(s'|s) = sum_a pi(a|s) P(s'|s,a) is the exact value of its double, and each row is "
      "divided exactly by its sum.";
  j["metadata"] = {{"generator", "apx gridworld"},
                   {"rows", spec.rows},
                   {"cols", spec.cols},
                   {"obstacles", cells(spec.obstacles)},
                   {"starts", starts},
                   {"goals", cells(spec.goals)},
                   {"sensors", sensors},
                   {"slip", spec.slip.str()},
                   {"detection", spec.detection.str()},
                   {"temperature", spec.temperature},
                   {"discount", spec.discount},
                   {"stop", spec.stop},
                   {"value_iteration_sweeps", g.sweeps},
                   {"softmax_q", softmax_q_name(spec.softmax_q)},
                   {"robot_policy_double", robot}};
  if (!final_v) j["metadata"]["softmax_q_note"] = "Q from the last in-place sweep: NOT the published code's rule";
  if (spec.uniform_start)
    j["metadata"]["uniform_start"] = "the start cell is drawn uniformly, as the published sampler draws it: NOT the paper's prior";
  if (spec.robot_lag) {
    j["metadata"]["robot_lag"] = "the robot's move from s_t follows its action drawn at s_{t-1} (at s_0 for the first): NOT the paper's model";
    j["name"] = g.model.name;
  }
  return j;
}

}  // namespace apx

// The grid world generator: the shipped model against an independent float computation of the
// published code's value iteration, exact rows, and clear errors for bad layouts.
#include <catch2/catch.hpp>
#include <cmath>
#include <cstdio>
#include <map>
#include <sstream>

#include "apx/common/error.hpp"
#include "apx/model/gridworld.hpp"
#include "helpers.hpp"

using namespace apx;

namespace {
// An independent reimplementation on a 6 x 6 array (no state indices), from gridworld.md.
struct FloatGrid {
  bool blocked[6][6] = {};
  double V[6][6] = {}, Q[6][6][5] = {};
  static constexpr int di[5] = {1, -1, 0, 0, 0}, dj[5] = {0, 0, 1, -1, 0};
  bool open(int i, int j) const { return i >= 0 && j >= 0 && i < 6 && j < 6 && !blocked[i][j]; }
  static bool goal(int i, int j) { return (i == 0 && j == 5) || (i == 5 && j == 5); }
  // adds p * f(landing cell) for a move by (a, b) from (i, j)
  template <class F>
  void land(int i, int j, int a, int b, double p, F f) const {
    if (open(i + a, j + b)) f(i + a, j + b, p); else f(i, j, p);
  }
  template <class F>
  void outcomes(int i, int j, int k, F f) const {
    if (k == 4) return f(i, j, 1.0);
    land(i, j, di[k], dj[k], 0.8, f);
    if (di[k] != 0) { land(i, j, 0, 1, 0.1, f); land(i, j, 0, -1, 0.1, f); }
    else { land(i, j, 1, 0, 0.1, f); land(i, j, -1, 0, 0.1, f); }
  }
};
}  // namespace

namespace {
// Value iteration as gridworld.md states it: in place, in the published sweep order, stopping when
// the largest signed rise of a sweep is at most 0.01; Q[i][j][k] keeps what the last sweep met.
FloatGrid paper_value_iteration() {
  FloatGrid g;
  for (auto [i, j] : std::vector<std::pair<int, int>>{{2, 1}, {5, 1}, {0, 2}, {3, 3}}) g.blocked[i][j] = true;
  std::istringstream order_text(
      "4 0 3 4 4 3 3 1 5 4 0 5 2 2 1 0 2 5 1 3 4 2 3 0 4 5 5 0 5 3 0 1 2 4 1 2 0 4 1 5 3 2 4 1 3 5 5 2 4 4 5 5 "
      "0 0 1 1 0 3 2 0 1 4 2 3");
  std::vector<std::pair<int, int>> order;
  for (int i, j; order_text >> i >> j;) order.emplace_back(i, j);
  REQUIRE(order.size() == 32);
  for (double rise = 1; rise > 0.01;) {
    rise = -1e300;
    for (const auto& cell : order) {
      const int i = cell.first, j = cell.second;  // not a structured binding: the lambda below captures them
      double best = -1e300;
      for (int k = 0; k < 5; ++k) {
        double q = 0;
        g.outcomes(i, j, k, [&](int a, int b, double p) { q += p * ((g.goal(i, j) ? 1.0 : 0.0) + 0.8 * g.V[a][b]); });
        g.Q[i][j][k] = q;
        best = std::max(best, q);
      }
      rise = std::max(rise, best - g.V[i][j]);
      g.V[i][j] = best;
    }
  }
  return g;
}

// The published code's softmax_policy, step by step: after value iteration, Q recomputed from
// the returned V for every state and action, logits log(exp(Q/0.01) / exp(V/0.01)), their
// softmax normalised per state.
std::vector<double> published_softmax(const FloatGrid& g, int i, int j) {
  std::vector<double> logit(5), pi(5);
  for (int k = 0; k < 5; ++k) {
    double q = 0;
    g.outcomes(i, j, k, [&](int a, int b, double p) { q += p * ((g.goal(i, j) ? 1.0 : 0.0) + 0.8 * g.V[a][b]); });
    logit[k] = std::log(std::exp(q / 0.01) / std::exp(g.V[i][j] / 0.01));
  }
  double z = 0;
  for (int k = 0; k < 5; ++k) z += std::exp(logit[k]);
  for (int k = 0; k < 5; ++k) pi[k] = std::exp(logit[k]) / z;
  return pi;
}

// The superseded rule (apx gridworld --softmax-q last-sweep): the Q met in the last sweep.
std::vector<double> last_sweep_softmax(const FloatGrid& g, int i, int j) {
  std::vector<double> pi(5);
  double z = 0;
  for (int k = 0; k < 5; ++k) z += pi[k] = std::exp((g.Q[i][j][k] - g.V[i][j]) / 0.01);
  for (double& x : pi) x /= z;
  return pi;
}

// Largest |model chain - chain from `softmax`| over all 32 rows; every row must sum to exactly 1.
template <class Softmax>
double chain_difference(const FloatGrid& g, const Model& m, Softmax softmax) {
  std::map<std::string, int> index;
  for (int s = 0; s < m.n_states(); ++s) index[m.states[s]] = s;
  auto name = [](int i, int j) { return "(" + std::to_string(i) + "," + std::to_string(j) + ")"; };
  double worst = 0;
  int rows = 0;
  for (int i = 0; i < 6; ++i)
    for (int j = 0; j < 6; ++j) {
      if (g.blocked[i][j]) continue;
      std::vector<double> chain(m.n_states(), 0.0);
      const std::vector<double> pi = softmax(g, i, j);
      for (int k = 0; k < 5; ++k)
        g.outcomes(i, j, k, [&](int a, int b, double p) { chain[index.at(name(a, b))] += pi[k] * p; });
      const int s = index.at(name(i, j));
      Rational sum = 0;
      for (int t = 0; t < m.n_states(); ++t) {
        worst = std::max(worst, std::abs(m.transition[s][t].convert_to<double>() - chain[t]));
        sum += m.transition[s][t];
      }
      CHECK(sum == 1);  // exactly
      ++rows;
    }
  CHECK(rows == 32);
  return worst;
}
}  // namespace

TEST_CASE("the shipped grid world matches an independent float computation to 1e-12", "[gridworld]") {
  const FloatGrid g = paper_value_iteration();
  Model m = load_model(test::model_path("gridworld.json"));
  REQUIRE(m.n_states() == 32);
  REQUIRE(m.n_actions() == 5);
  REQUIRE(m.n_obs() == 6);
  REQUIRE(m.initial_support.size() == 3);
  std::map<std::string, int> index;
  for (int s = 0; s < m.n_states(); ++s) index[m.states[s]] = s;
  auto name = [](int i, int j) { return "(" + std::to_string(i) + "," + std::to_string(j) + ")"; };
  CHECK(m.initial[index.at(name(3, 0))] == Rational(1, 10));
  CHECK(m.initial[index.at(name(0, 3))] == Rational(2, 5));
  CHECK(m.initial[index.at(name(5, 2))] == Rational(1, 2));
  const double worst = chain_difference(g, m, published_softmax);
  INFO("largest difference from the published softmax_policy's chain " << worst);
  CHECK(worst < 1e-12);
  // the superseded rule is a different chain (the test can tell them apart) and is still built
  // exactly by --softmax-q last-sweep
  CHECK(chain_difference(g, m, last_sweep_softmax) > 0.05);
  GridWorldSpec old_rule;
  old_rule.softmax_q = GridWorldSpec::SoftmaxQ::kLastSweep;
  const double worst_old = chain_difference(g, build_gridworld(old_rule).model, last_sweep_softmax);
  INFO("largest difference of --softmax-q last-sweep from the last sweep's chain " << worst_old);
  CHECK(worst_old < 1e-12);
  CHECK(chain_difference(g, build_gridworld(old_rule).model, published_softmax) > 0.05);
  // the generator reproduces the shipped file
  GridWorldSpec spec;
  GridWorld built = build_gridworld(spec);
  CHECK(built.model.transition == m.transition);
  CHECK(built.model.emission == m.emission);
  // sensors: no false positives, detection 9/10 in coverage
  const int s13 = index.at(name(1, 3)), s00 = index.at(name(0, 0));
  CHECK(m.emission[s13][0][0] == Rational(9, 10));
  CHECK(m.emission[s13][0][5] == Rational(1, 10));
  CHECK(m.emission[s00][0][5] == 1);
  for (int k = 0; k < 5; ++k) CHECK(m.emission[s00][k][k] == 0);
}

TEST_CASE("grid world variants: bad layouts are refused with the option and the fix", "[gridworld]") {
  GridWorldSpec s;
  s.starts = {{{2, 1}, Rational(1)}};  // an obstacle
  CHECK_THROWS_WITH(build_gridworld(s), Catch::Contains("option starts") && Catch::Contains("obstacle"));
  s = GridWorldSpec{};
  s.starts = {{{0, 0}, Rational(1, 3)}, {{1, 0}, Rational(1, 3)}};
  CHECK_THROWS_WITH(build_gridworld(s), Catch::Contains("sum to 2/3"));
  s = GridWorldSpec{};
  s.goals = {{9, 9}};
  CHECK_THROWS_WITH(build_gridworld(s), Catch::Contains("outside"));
  s = GridWorldSpec{};
  s.discount = 1;
  CHECK_THROWS_AS(build_gridworld(s), InputError);
  // a variant: 3 x 3, no obstacles, one sensor, two types, exact and stochastic rows
  s = GridWorldSpec{};
  s.rows = s.cols = 3;
  s.obstacles.clear();
  s.starts = {{{0, 0}, Rational(1, 2)}, {{2, 0}, Rational(1, 2)}};
  s.goals = {{2, 2}};
  s.sensors = {{{1, 1}, {1, 2}}};
  GridWorld g = build_gridworld(s);
  CHECK(g.model.n_states() == 9);
  CHECK(g.model.n_obs() == 2);
  for (const auto& row : g.model.transition) {
    Rational sum = 0;
    for (const auto& x : row) sum += x;
    CHECK(sum == 1);
  }
}

TEST_CASE("the lagged-robot variant: pair states, exact rows, the same observations", "[gridworld]") {
  GridWorldSpec s;
  s.robot_lag = true;
  GridWorld g = build_gridworld(s);
  const Model& m = g.model;
  CHECK(m.n_states() > 32);
  REQUIRE(m.initial_support.size() == 3);
  CHECK(m.states[0] == "(3,0)<-(3,0)");
  CHECK(m.initial[0] == Rational(1, 10));
  CHECK(m.n_obs() == 6);
  for (const auto& row : m.transition) {
    Rational sum = 0;
    for (const auto& x : row) sum += x;
    CHECK(sum == 1);
  }
  // the first move from (s0, s0) is the plain chain's row of s0
  GridWorld plain = build_gridworld(GridWorldSpec{});
  for (int t = 0; t < m.n_states(); ++t)
    if (m.transition[0][t] != 0) {
      const std::string cell = m.states[t].substr(0, m.states[t].find("<-"));
      int s_t = -1;
      for (int k = 0; k < 32; ++k)
        if (plain.model.states[k] == cell) s_t = k;
      REQUIRE(s_t >= 0);
      CHECK(std::abs(m.transition[0][t].convert_to<double>() - plain.model.transition[0][s_t].convert_to<double>()) < 1e-15);
    }
}

TEST_CASE("the pair-chain generator is built on the published softmax's chain", "[gridworld]") {
  // P((t, s) | (s, prev)) = sum_k pi(k | prev) P(t | s, k), with pi the published softmax_policy,
  // recomputed independently; every row's targets are pairs (t, s).
  const FloatGrid g = paper_value_iteration();
  GridWorldSpec spec;
  spec.robot_lag = true;
  const Model m = build_gridworld(spec).model;
  auto cell = [](const std::string& text) {
    int i = -1, j = -1;
    REQUIRE(std::sscanf(text.c_str(), "(%d,%d)", &i, &j) == 2);
    return std::make_pair(i, j);
  };
  auto split = [&](const std::string& name) {
    const auto arrow = name.find("<-");
    REQUIRE(arrow != std::string::npos);
    return std::make_pair(cell(name.substr(0, arrow)), cell(name.substr(arrow + 2)));
  };
  double worst = 0;
  for (int r = 0; r < m.n_states(); ++r) {
    const auto [s, prev] = split(m.states[r]);
    const std::vector<double> pi = published_softmax(g, prev.first, prev.second);
    std::map<std::pair<int, int>, double> expected;
    for (int k = 0; k < 5; ++k)
      g.outcomes(s.first, s.second, k, [&](int a, int b, double p) { expected[{a, b}] += pi[k] * p; });
    for (int c = 0; c < m.n_states(); ++c) {
      if (m.transition[r][c] == 0) continue;
      const auto [t, from] = split(m.states[c]);
      CHECK(from == s);
      worst = std::max(worst, std::abs(m.transition[r][c].convert_to<double>() - expected[t]));
      expected.erase(t);
    }
    for (const auto& [t, p] : expected) worst = std::max(worst, p);  // a missing target
  }
  INFO("largest difference " << worst);
  CHECK(worst < 1e-12);
  // built on the last sweep's chain instead, it differs
  spec.softmax_q = GridWorldSpec::SoftmaxQ::kLastSweep;
  CHECK(build_gridworld(spec).model.transition != m.transition);
}

TEST_CASE("the uniform-start generator: prior 1/n on the start cells, the same chain", "[gridworld]") {
  GridWorldSpec spec;
  spec.uniform_start = true;
  const Model u = build_gridworld(spec).model;
  const Model plain = build_gridworld(GridWorldSpec{}).model;
  REQUIRE(u.initial_support == plain.initial_support);
  for (int s : u.initial_support) CHECK(u.initial[s] == Rational(1, 3));
  CHECK(u.transition == plain.transition);
  CHECK(u.emission == plain.emission);
  spec.robot_lag = true;
  const Model both = build_gridworld(spec).model;
  REQUIRE(both.initial_support.size() == 3);
  for (int s : both.initial_support) CHECK(both.initial[s] == Rational(1, 3));
}

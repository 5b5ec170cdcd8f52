// `apx gridworld [options] > model.json`: the paper's grid world, or a variant, as apx-model/1.
#include <cmath>
#include <cstdlib>
#include <iostream>
#include <sstream>

#include "apx/common/error.hpp"
#include "apx/model/gridworld.hpp"
#include "cli.hpp"

namespace apx::cli {
namespace {
std::vector<std::string> split_items(const std::string& text) {
  std::vector<std::string> out;
  std::string cur;
  for (char ch : text + " ") {
    if (ch == ' ' || ch == ';' || ch == '\t') {
      if (!cur.empty()) out.push_back(cur);
      cur.clear();
    } else {
      cur += ch;
    }
  }
  return out;
}

Cell parse_cell(const std::string& item, const std::string& option) {
  std::string t = item;
  if (t.size() >= 2 && t.front() == '(' && t.back() == ')') t = t.substr(1, t.size() - 2);
  auto comma = t.find(',');
  auto digits = [](const std::string& s) { return !s.empty() && s.size() < 6 && s.find_first_not_of("0123456789") == std::string::npos; };
  if (comma == std::string::npos || !digits(t.substr(0, comma)) || !digits(t.substr(comma + 1)))
    throw InputError("", option, "'" + item + "' is not a cell", "write cells as i,j (e.g. 3,0), separated by spaces");
  return Cell{std::atoi(t.substr(0, comma).c_str()), std::atoi(t.substr(comma + 1).c_str())};
}

std::vector<Cell> parse_cells(const std::string& text, const std::string& option) {
  std::vector<Cell> out;
  for (const auto& item : split_items(text)) out.push_back(parse_cell(item, option));
  return out;
}

Rational parse_probability(const std::string& text, const std::string& option) {
  auto q = parse_rational(text);
  if (!q) throw InputError("", option, "'" + text + "' is not an exact rational", "write e.g. 1/10 or 0.1");
  return *q;
}

double parse_positive_double(const std::string& text, const std::string& option) {
  char* end = nullptr;
  double v = std::strtod(text.c_str(), &end);
  if (text.empty() || *end != '\0' || !std::isfinite(v))
    throw InputError("", option, "'" + text + "' is not a number", "write e.g. 0.01");
  return v;
}
}  // namespace

namespace {
struct GridWorldArgs {
  int rows = 6, cols = 6;
  std::string obstacles = "2,1 5,1 0,2 3,3", starts = "3,0:1/10 0,3:2/5 5,2:1/2", goals = "0,5 5,5";
  std::vector<std::string> sensors;
  std::string slip = "1/10", detection = "9/10", temperature = "0.01", discount = "0.8", stop = "0.01", sweep;
  std::string output;
  std::string softmax_q = "final-v";
  bool robot_lag = false, uniform_start = false;
};

// The spec the options describe (each list and number checked, exact where it is a probability).
GridWorldSpec gridworld_spec(const GridWorldArgs& a) {
  GridWorldSpec s;
  s.rows = a.rows;
  s.cols = a.cols;
  s.obstacles = parse_cells(a.obstacles, "--obstacles");
  s.starts.clear();
  for (const auto& item : split_items(a.starts)) {
    auto colon = item.find(':');
    if (colon == std::string::npos)
      throw InputError("", "--starts", "'" + item + "' has no prior", "write cell:prior, e.g. 3,0:1/10");
    s.starts.emplace_back(parse_cell(item.substr(0, colon), "--starts"), parse_probability(item.substr(colon + 1), "--starts"));
  }
  s.goals = parse_cells(a.goals, "--goals");
  if (!a.sensors.empty()) {
    s.sensors.clear();
    for (const auto& t : a.sensors) s.sensors.push_back(parse_cells(t, "--sensor"));
  }
  s.slip = parse_probability(a.slip, "--slip");
  s.detection = parse_probability(a.detection, "--detection");
  s.temperature = parse_positive_double(a.temperature, "--temperature");
  s.discount = parse_positive_double(a.discount, "--discount");
  s.stop = parse_positive_double(a.stop, "--stop");
  s.sweep_order = parse_cells(a.sweep, "--sweep-order");
  s.robot_lag = a.robot_lag;
  s.uniform_start = a.uniform_start;
  s.softmax_q = softmax_q_of(a.softmax_q);
  return s;
}
}  // namespace

void add_gridworld(CLI::App& app) {
  auto args = std::make_shared<GridWorldArgs>();
  auto* cmd = app.add_subcommand(
      "gridworld",
      "writes the paper's grid world (Section VI), or a variant, as an apx-model/1 file. The robot's policy comes "
      "from value iteration and a softmax in doubles, in the published code's order of operations (Q recomputed from "
      "the final V); each entry of its chain P(s'|s) is the exact value of its double, each row divided exactly by "
      "its sum. Cells are i,j; lists are separated by spaces.");
  cmd->add_option("--rows", args->rows, "grid rows (default 6)")->check(CLI::Range(1, 100));
  cmd->add_option("--cols", args->cols, "grid columns (default 6)")->check(CLI::Range(1, 100));
  cmd->add_option("--obstacles", args->obstacles, "obstacle cells (default \"2,1 5,1 0,2 3,3\"; \"\" for none)");
  cmd->add_option("--starts", args->starts, "start cells with exact priors, type 1 first (default \"3,0:1/10 0,3:2/5 5,2:1/2\")");
  cmd->add_option("--goals", args->goals, "goal cells, reward 1 (default \"0,5 5,5\")");
  cmd->add_option("--sensor", args->sensors,
                  "one sensor's coverage, repeat per sensor (default the paper's five: \"1,3 1,4 2,3 2,4\", ...)");
  cmd->add_option("--slip", args->slip, "probability of each perpendicular slip, exact (default 1/10)");
  cmd->add_option("--detection", args->detection, "P(sensor fires | robot covered), exact (default 9/10)");
  cmd->add_option("--temperature", args->temperature, "robot softmax temperature (default 0.01)");
  cmd->add_option("--discount", args->discount, "value-iteration discount (default 0.8)");
  cmd->add_option("--stop", args->stop, "stop sweeping when max_s (V_new - V_old) <= this (default 0.01)");
  cmd->add_option("--sweep-order", args->sweep,
                  "in-place sweep order, every free cell once (default: the published code's order on the paper's "
                  "layout, row-major otherwise)");
  cmd->add_option("--output,-o", args->output, "write here instead of standard output");
  cmd->add_option("--softmax-q", args->softmax_q,
                  "which Q the robot's softmax uses: final-v (default; the published code's softmax_policy: Q recomputed "
                  "from the final V, logits log(exp(Q/tau)/exp(V/tau))) or last-sweep (NOT the paper's model: the Q met "
                  "in the last in-place sweep, with a partly updated V)")
      ->check(CLI::IsMember({"final-v", "last-sweep"}));
  cmd->add_flag("--uniform-start", args->uniform_start,
                "NOT the paper's model: prior 1/n on each of the --starts cells (their priors are replaced), as the "
                "published sampler draws its start cell; to build a generator for crosscheck --generator");
  cmd->add_flag("--robot-lag", args->robot_lag,
                "NOT the paper's model: the robot moves by the action it drew at the previous state (hidden state "
                "(s_t, s_{t-1})), to test a hypothesis about the published run");
  cmd->callback([args] {
    const GridWorldArgs& a = *args;
    const GridWorldSpec s = gridworld_spec(a);
    GridWorld g = build_gridworld(s);
    const std::string text = gridworld_json(g, s).dump(1) + "\n";
    if (a.output.empty()) {
      std::cout << text;
    } else {
      write_file_whole(a.output, text, "the model");
    }
    std::cerr << "apx gridworld: " << g.model.n_states() << " states, " << g.model.n_actions() << " queries, "
              << g.model.n_obs() << " observations; value iteration stopped after " << g.sweeps << " sweeps\n";
    throw CLI::RuntimeError(0);
  });
}

}  // namespace apx::cli

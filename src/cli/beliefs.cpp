// `apx beliefs MODEL POLICY --horizon T --type K`: the posterior over the types along sampled
// trajectories that start in type K (the paper's Fig. 2b-d). The trajectories are sampled;
// each posterior P(s0 | y_{0:t}) along them is exact (rational, independent of the policy).
// With --expected: no sampling; the certified expected posterior of the true type at every step,
// for every type (bounds.hpp). --compare POLICY adds a second policy to either.
#include <algorithm>
#include <iomanip>
#include <iostream>
#include <sstream>

#include "apx/engine/bounds.hpp"
#include "apx/common/error.hpp"
#include "apx/sampling/sampler.hpp"
#include "cli.hpp"

namespace apx::cli {

namespace {
// E[P(S0 = k | Y_{0:t}) | S0 = k] for every step and type, certified, per policy.
void expected_posteriors(const Model& m, const std::vector<Policy>& policies, const std::vector<std::string>& labels,
                         int horizon, const std::string& csv_path, const std::string& plot) {
  check_writable(csv_path, "the table");  // before the runs, not after
  const std::size_t S = m.initial_support.size();
  std::vector<BoundsResult> results;
  for (const Policy& p : policies) {
    BoundsOptions o;
    o.horizon = horizon;
    o.posterior = true;
    o.max_beliefs = 5e7;
    results.push_back(bounds_policy_entropy(m, p, o));
  }
  std::ostringstream csv;
  csv << "step";
  for (std::size_t pi = 0; pi < results.size(); ++pi)
    for (std::size_t k = 0; k < S; ++k) csv << "," << (pi ? "compare_" : "") << "type" << k + 1 << "_lower," << (pi ? "compare_" : "") << "type" << k + 1 << "_upper";
  csv << "\n" << std::setprecision(17);
  for (int t = 0; t <= horizon; ++t) {
    csv << t;
    for (const auto& r : results)
      for (std::size_t k = 0; k < S; ++k) csv << "," << r.posterior_lower[t * S + k] << "," << r.posterior_upper[t * S + k];
    csv << "\n";
  }
  write_file_whole(csv_path, csv.str(), "the table");
  std::cout << "expected posterior of the true type, E[P(S0=k | Y_{0:t}) | S0=k]: certified (two passes in doubles rounded "
               "down and up), shown as the lower end to 4 decimals; widest enclosure ";
  double widest = 0;
  for (const auto& r : results)
    for (std::size_t i = 0; i < r.posterior_lower.size(); ++i) widest = std::max(widest, r.posterior_upper[i] - r.posterior_lower[i]);
  std::cout << widest << "\n";
  for (std::size_t pi = 0; pi < results.size(); ++pi) {
    std::cout << "\n" << labels[pi] << " (" << policies[pi].file << ")\nstep";
    for (std::size_t k = 0; k < S; ++k) std::cout << "  type " << k + 1;
    std::cout << "\n" << std::fixed << std::setprecision(4);
    for (int t = 0; t <= horizon; ++t) {
      std::cout << std::setw(4) << t;
      for (std::size_t k = 0; k < S; ++k) std::cout << "  " << std::setw(6) << results[pi].posterior_lower[t * S + k];
      std::cout << "\n";
    }
    std::cout.unsetf(std::ios::floatfield);
  }
  std::cout << "table " << csv_path << "\n";
  if (!plot.empty()) {
    std::ostringstream g;
    g << "set datafile separator ','\nset key below\nset grid\nset yrange [0:1]\n"
      << "set xlabel 'step t'\nset ylabel 'E[ P(true type | Y_{0:t}) ] (certified)'\n"
      << "set title 'expected posterior of the true type'\nplot ";
    for (std::size_t pi = 0; pi < results.size(); ++pi)
      for (std::size_t k = 0; k < S; ++k)
        g << (pi + k ? ", \\\n     " : "") << "'" << csv_path << "' every ::1 using 1:" << 2 + 2 * (pi * S + k) << " with linespoints dt "
          << (pi ? 2 : 1) << " lc " << k + 1 << " title '" << labels[pi] << ", type " << k + 1 << "'";
    g << "\n";
    render_gnuplot(plot, g.str());
  }
}
}  // namespace

namespace {
struct BeliefsArgs {
  std::string model, policy, horizon, csv = "apx-beliefs.csv", plot, compare, label = "policy",
                                          compare_label = "compare";
  int type = 1, samples = 1;
  std::uint64_t seed = 1;
  bool expected = false;
};

// Per policy: the mean over the sampled trajectories (from type `type`) of the exact posterior of
// each type at each step.
std::vector<std::vector<std::vector<double>>> sampled_posteriors(const Model& m, const std::vector<Policy>& policies,
                                                                 const SamplerOptions& o, int type) {
  const int S = static_cast<int>(m.initial_support.size());
  std::vector<std::vector<std::vector<double>>> means;
  for (const Policy& pol : policies) {
    auto paths = Sampler(m, pol).paths(o, type - 1);
    std::vector<std::vector<double>> mean(o.horizon + 1, std::vector<double>(S, 0.0));
    for (const auto& y : paths)
      for (int t = 0; t <= o.horizon; ++t) {
        std::vector<int> a(y.actions.begin(), y.actions.begin() + t + 1), ob(y.observations.begin(), y.observations.begin() + t + 1);
        std::vector<Rational> joint(S);
        Rational total = 0;
        for (int j = 0; j < S; ++j) {
          const int s0 = m.initial_support[j];
          joint[j] = m.initial[s0] * sequence_probability(m, a, ob, s0);
          total += joint[j];
        }
        for (int j = 0; j < S; ++j) mean[t][j] += Rational(joint[j] / total).convert_to<double>() / o.samples;
      }
    means.push_back(std::move(mean));
  }
  return means;
}

void write_beliefs_csv(const std::string& path, const std::vector<std::vector<std::vector<double>>>& means, int S, int horizon) {
  std::ostringstream csv;
  csv << "step";
  for (std::size_t pi = 0; pi < means.size(); ++pi)
    for (int j = 0; j < S; ++j) csv << "," << (pi ? "compare_" : "") << "type" << j + 1;
  csv << "\n" << std::setprecision(12);
  for (int t = 0; t <= horizon; ++t) {
    csv << t;
    for (const auto& mn : means)
      for (int j = 0; j < S; ++j) csv << "," << mn[t][j];
    csv << "\n";
  }
  write_file_whole(path, csv.str(), "the table");
}

void print_beliefs(const BeliefsArgs& a, const Model& m, const std::vector<Policy>& policies, const std::vector<std::string>& labels,
                   const std::vector<std::vector<std::vector<double>>>& means, const SamplerOptions& o) {
  const int S = static_cast<int>(m.initial_support.size());
  const auto& mean = means[0];
  std::cout << (o.samples == 1 ? "one sampled trajectory" : "mean over " + std::to_string(o.samples) + " sampled trajectories")
            << " from type " << a.type << " (" << m.states[m.initial_support[a.type - 1]]
            << "); posteriors exact per trajectory, printed as doubles\n"
            << labels[0] << " (" << policies[0].file << ")\n"
            << "step";
  for (int j = 0; j < S; ++j) std::cout << "  type " << j + 1;
  std::cout << "\n" << std::fixed << std::setprecision(4);
  for (int t = 0; t <= o.horizon; ++t) {
    std::cout << std::setw(4) << t;
    for (int j = 0; j < S; ++j) std::cout << "  " << std::setw(6) << mean[t][j];
    std::cout << "\n";
  }
  if (means.size() > 1) {  // each column as wide as its label
    const int w0 = std::max<int>(6, static_cast<int>(labels[0].size())), w1 = std::max<int>(6, static_cast<int>(labels[1].size()));
    std::cout << "\n" << labels[1] << " (" << policies[1].file << ", the same seeds): the true type's posterior\n"
              << "step  " << std::left << std::setw(w0) << labels[0] << "  " << labels[1] << "\n" << std::right;
    for (int t = 0; t <= o.horizon; ++t)
      std::cout << std::setw(4) << t << "  " << std::setw(w0) << means[0][t][a.type - 1] << "  " << std::setw(w1)
                << means[1][t][a.type - 1] << "\n";
  }
  std::cout << "table " << a.csv << "\n";
}

void plot_beliefs(const BeliefsArgs& a, const std::vector<std::string>& labels, std::size_t policies, int S, int samples) {
  std::ostringstream g;
  g << "set datafile separator ','\nset key below\nset grid\nset yrange [0:1]\n"
    << "set xlabel 'step t'\nset ylabel 'P(type | y_{0:t})'\n"
    << "set title 'true type " << a.type << (samples == 1 ? ", one sampled trajectory" : ", mean over samples") << "'\n";
  if (policies == 1)
    g << "plot for [k=2:" << S + 1 << "] '" << a.csv << "' every ::1 using 1:k with linespoints title sprintf('type %d', k-1)\n";
  else  // the true type's posterior under both policies
    g << "plot '" << a.csv << "' every ::1 using 1:" << 1 + a.type << " with linespoints lw 2 title '" << labels[0]
      << "', '' every ::1 using 1:" << 1 + S + a.type << " with linespoints title '" << labels[1] << "'\n";
  render_gnuplot(a.plot, g.str());
  std::cout << "figure " << a.plot << ".png, " << a.plot << ".svg\n";
}

void run_beliefs(const BeliefsArgs& a) {
  Model m = load_model(a.model);
  Policy p = load_policy(a.policy, m);
  note_file_horizon(m, parse_horizon(a.horizon));
  std::vector<Policy> policies{p};
  std::vector<std::string> labels{a.label};
  if (!a.compare.empty()) {
    policies.push_back(load_policy(a.compare, m));
    labels.push_back(a.compare_label);
  }
  if (a.expected) return expected_posteriors(m, policies, labels, parse_horizon(a.horizon), a.csv, a.plot);
  SamplerOptions o;
  o.horizon = parse_horizon(a.horizon);
  if (o.horizon > 1000) throw WorkRefused("beliefs: horizon over 1000");
  o.samples = a.samples;
  o.seed = a.seed;
  const int S = static_cast<int>(m.initial_support.size());
  if (a.type > S) throw InputError("", "--type", "the model has " + std::to_string(S) + " types", "give 1 .. " + std::to_string(S));
  const auto means = sampled_posteriors(m, policies, o, a.type);
  write_beliefs_csv(a.csv, means, S, o.horizon);
  print_beliefs(a, m, policies, labels, means, o);
  if (!a.plot.empty()) plot_beliefs(a, labels, means.size(), S, o.samples);
}
}  // namespace

void add_beliefs(CLI::App& app) {
  auto args = std::make_shared<BeliefsArgs>();
  auto* cmd = app.add_subcommand(
      "beliefs",
      "the posterior of every type along trajectories sampled from type K (Fig. 2b-d): with --samples 1 one "
      "trajectory, otherwise the mean over the samples (sampled) of the exact posteriors; with --expected the "
      "certified expected posterior of the true type instead, without sampling");
  add_model_argument(cmd, args->model);
  add_policy_argument(cmd, args->policy)->required();
  add_horizon_option(cmd, args->horizon);
  cmd->add_option("--type", args->type, "the true type: 1 .. |S0| in the model's order of initial states (default 1)")
      ->check(CLI::Range(1, 100000));
  cmd->add_option("--samples", args->samples, "trajectories (default 1)")->check(CLI::Range(1, 1000000));
  add_seed_option(cmd, args->seed, "seed (default 1)");
  cmd->add_option("--csv", args->csv, "table to write: step, then the posterior of each type (default apx-beliefs.csv)");
  cmd->add_option("--plot", args->plot, "write PREFIX.png and PREFIX.svg with gnuplot");
  cmd->add_flag("--expected", args->expected,
                "no sampling: the certified expected posterior of the true type, E[P(S0=k | Y_{0:t}) | S0=k], at every "
                "step t for every type k (two passes in doubles rounded down and up)");
  cmd->add_option("--compare", args->compare, "a second policy, sampled with the same seeds (or, with --expected, evaluated alike)");
  cmd->add_option("--label", args->label, "the policy's name in the table and the figure (default \"policy\")");
  cmd->add_option("--compare-label", args->compare_label, "the second policy's name (default \"compare\")");
  cmd->callback([args] {
    run_beliefs(*args);
    throw CLI::RuntimeError(0);
  });
}

}  // namespace apx::cli

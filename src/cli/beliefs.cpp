// `apx beliefs MODEL POLICY --horizon T --type K`: the posterior over the types along sampled
// trajectories that start in type K (the paper's Fig. 2b-d). The trajectories are sampled;
// each posterior P(s0 | y_{0:t}) along them is exact (rational, independent of the policy).
#include <fstream>
#include <iomanip>
#include <iostream>
#include <sstream>

#include "apx/error.hpp"
#include "apx/sampler.hpp"
#include "cli.hpp"

namespace apx::cli {

void add_beliefs(CLI::App& app) {
  struct Args {
    std::string model, policy, horizon, csv = "apx-beliefs.csv", plot;
    int type = 1, samples = 1;
    std::uint64_t seed = 1;
  };
  auto args = std::make_shared<Args>();
  auto* cmd = app.add_subcommand(
      "beliefs",
      "the posterior of every type along trajectories sampled from type K (Fig. 2b-d): with --samples 1 one "
      "trajectory, otherwise the mean over the samples (sampled) of the exact posteriors");
  cmd->add_option("model", args->model, "model file (apx-model/1)")->required();
  cmd->add_option("policy", args->policy, "policy file (apx-policy/1)")->required();
  cmd->add_option("--horizon,-T", args->horizon, "horizon T")->required();
  cmd->add_option("--type", args->type, "the true type: 1 .. |S0| in the model's order of initial states (default 1)")
      ->check(CLI::Range(1, 100000));
  cmd->add_option("--samples", args->samples, "trajectories (default 1)")->check(CLI::Range(1, 1000000));
  cmd->add_option("--seed", args->seed, "seed (default 1)");
  cmd->add_option("--csv", args->csv, "table to write: step, then the posterior of each type (default apx-beliefs.csv)");
  cmd->add_option("--plot", args->plot, "write PREFIX.png and PREFIX.svg with gnuplot");
  cmd->callback([args] {
    Model m = load_model(args->model);
    Policy p = load_policy(args->policy, m);
    SamplerOptions o;
    o.horizon = parse_horizon(args->horizon);
    if (o.horizon > 1000) throw WorkRefused("beliefs: horizon over 1000");
    o.samples = args->samples;
    o.seed = args->seed;
    const int S = static_cast<int>(m.initial_support.size());
    if (args->type > S) throw InputError("", "--type", "the model has " + std::to_string(S) + " types", "give 1 .. " + std::to_string(S));
    auto paths = Sampler(m, p).paths(o, args->type - 1);
    // mean over the trajectories of the exact posterior at each step t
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
    std::ofstream csv(args->csv);
    csv << "step";
    for (int j = 0; j < S; ++j) csv << ",type" << j + 1;
    csv << "\n" << std::setprecision(12);
    for (int t = 0; t <= o.horizon; ++t) {
      csv << t;
      for (int j = 0; j < S; ++j) csv << "," << mean[t][j];
      csv << "\n";
    }
    if (!csv) throw InputError(args->csv, "", "cannot write the table", "check the directory and permissions");
    csv.close();
    std::cout << (o.samples == 1 ? "one sampled trajectory" : "mean over " + std::to_string(o.samples) + " sampled trajectories")
              << " from type " << args->type << " (" << m.states[m.initial_support[args->type - 1]]
              << "); posteriors exact per trajectory, printed as doubles\n"
              << "step";
    for (int j = 0; j < S; ++j) std::cout << "  type " << j + 1;
    std::cout << "\n" << std::fixed << std::setprecision(4);
    for (int t = 0; t <= o.horizon; ++t) {
      std::cout << std::setw(4) << t;
      for (int j = 0; j < S; ++j) std::cout << "  " << std::setw(6) << mean[t][j];
      std::cout << "\n";
    }
    if (!args->plot.empty()) {
      std::ostringstream g;
      g << "set datafile separator ','\nset key outside right\nset grid\nset yrange [0:1]\n"
        << "set xlabel 'step t'\nset ylabel 'P(type | y_{0:t})'\n"
        << "set title 'true type " << args->type << (o.samples == 1 ? ", one sampled trajectory" : ", mean over samples") << "'\n"
        << "plot for [k=2:" << S + 1 << "] '" << args->csv << "' every ::1 using 1:k with linespoints title sprintf('type %d', k-1)\n";
      render_gnuplot(args->plot, g.str());
    }
    throw CLI::RuntimeError(0);
  });
}

}  // namespace apx::cli

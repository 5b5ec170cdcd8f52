// `apx train MODEL --memory K --horizon T ...`: the paper's policy-gradient algorithm.
#include <algorithm>
#include <filesystem>
#include <cstdlib>
#include <iomanip>
#include <iostream>
#include <sstream>
#include <nlohmann/json.hpp>

#include "apx/common/error.hpp"
#include "apx/common/json_input.hpp"
#include "apx/sampling/training.hpp"
#include "checkpoint.hpp"
#include "cli.hpp"

namespace apx::cli {

namespace {
struct TrainArgs {
  std::string model, horizon, init = "uniform01", gradient, output = "apx-trained-policy.json",
              log = "apx-train-log.csv", progress = "auto", log_base, plot, compare, compare_title = "compared run";
  int memory, samples, iterations, threads;  // these, gradient, log_base: table options (add_table_option)
  double step;
  std::uint64_t seed;
  CheckpointArgs checkpoint;
};

// The initial logits: --init uniform01, zero, or a logits policy FILE of the same memory.
std::vector<double> initial_logits(const TrainArgs& a, const Model& m, const Policy& structure) {
  std::vector<double> theta;
  if (a.init == "uniform01") {
    theta = initial_logits_uniform01(structure.n_params(), a.seed);
  } else if (a.init == "zero") {
    theta.assign(structure.n_params(), 0.0);
  } else {
    if (!std::filesystem::exists(a.init))
      throw InputError("", "--init", "\"" + a.init + "\" is neither a choice nor a file",
                       "the choices are uniform01 (logits uniform in [0,1)), zero, or a logits policy FILE");
    Policy p = load_policy(a.init, m);
    if (p.param != Parameterization::Logits)
      throw InputError(a.init, "/parameterization", "--init needs a logits policy", "give a policy with \"parameterization\": \"logits\"");
    if (p.memory != a.memory)
      throw InputError(a.init, "/memory", "has memory " + std::to_string(p.memory) + ", not --memory " + std::to_string(a.memory),
                       "pass --memory " + std::to_string(p.memory));
    for (const auto& row : p.values)
      for (const auto& x : row) theta.push_back(x.convert_to<double>());
  }
  return theta;
}

// The convergence curve (PREFIX.png, PREFIX.svg), beside the --compare run's.
void plot_training(const TrainArgs& a, const TrainOptions& o) {
  std::ostringstream g;
  const bool exact = o.gradient == GradientSource::Exact;
  // the log axis ends at the last iteration, not at the next power of ten
  g << "set datafile separator ','\nset key top right\nset grid\nset xlabel 'iteration (log scale)'\nset logscale x\n"
    << "set xrange [1:" << std::max(2, o.iterations) << "]\n"
    << "set ylabel '" << (exact ? "H(S0 | Y)" : "sampled estimate of H(S0 | Y)") << " (" << (o.log2 ? "bits" : "nats")
    << ")'\n"
    << "set title 'policy gradient, " << (exact ? "exact gradient (every sequence, doubles)" : "M = " + std::to_string(o.samples))
    << ", T = " << o.horizon << ", step " << o.step << "'\nplot ";
  // the compared run first, so that this run's curve stays on top
  if (!a.compare.empty())
    g << "'" << a.compare << "' every ::1 using 1:2 with lines title '" << a.compare_title << "', \\\n     ";
  g << "'" << a.log << "' every ::1 using 1:2 with lines lw 2 title 'apx train, "
    << (exact ? "exact gradient" : "sampled gradient") << " (seed " << o.seed << ")'\n";
  render_gnuplot(a.plot, g.str());
}

// The final policy as apx-policy/1 text, saying how it was trained.
std::string trained_policy_text(const Policy& structure, const Model& m, const std::vector<double>& theta, const TrainOptions& o) {
  std::ostringstream out;
  const std::string source = o.gradient == GradientSource::Exact ? "the engine's gradient (double enumeration)"
                                                                 : "the sampled gradient, M = " + std::to_string(o.samples);
  out << logits_policy_json(structure, m, theta,
                            "apx train: " + std::to_string(o.iterations) + " iterations of " + source + ", step " +
                                std::to_string(o.step) + ", T = " + std::to_string(o.horizon) + ", seed " +
                                std::to_string(o.seed))
             .dump(1)
      << "\n";
  return out.str();
}

void run_train(const TrainArgs& a) {
  Model m = load_model(a.model);
  Policy structure = zero_logits_policy(m, a.memory);
  TrainOptions o;
  o.horizon = parse_horizon(a.horizon);
  note_file_horizon(m, o.horizon);
  if (o.horizon > kMaxHorizon) throw WorkRefused("horizon over the limit of " + std::to_string(kMaxHorizon));
  o.samples = a.samples;
  o.iterations = a.iterations;
  o.step = a.step;
  o.seed = a.seed;
  o.threads = a.threads;
  o.log2 = a.log_base == "2";
  o.gradient = a.gradient == "exact" ? GradientSource::Exact : GradientSource::Sampled;
  std::vector<double> theta = initial_logits(a, m, structure);
  // both files are written whole at the end; whether they can be is checked now
  check_writable(a.log, "the log");
  check_writable(a.output, "the policy");
  // what the run depends on (not --threads: the results do not): a checkpoint of another run is refused
  std::ostringstream initial;
  for (double x : theta) initial << exact_decimal(x) << ",";
  Checkpoint checkpoint(a.checkpoint, "train", {
      {"model", fingerprint(model_to_json(m).dump())},
      {"initial logits", fingerprint(initial.str())},
      {"options", "memory " + std::to_string(a.memory) + ", horizon " + std::to_string(o.horizon) + ", samples " +
                      std::to_string(o.samples) + ", iterations " + std::to_string(o.iterations) + ", step " +
                      exact_decimal(o.step) + ", seed " + std::to_string(o.seed) + ", gradient " + a.gradient +
                      ", log base " + a.log_base}});
  std::ostringstream log;
  log << "iteration,entropy,se,gradient_norm,seconds\n" << std::setprecision(17);
  if (const nlohmann::json& state = checkpoint.state(); !state.is_null()) {
    const auto& saved = state.at("theta");
    if (saved.size() != theta.size())
      throw InputError(checkpoint.file(), "/state/theta", "has the wrong number of logits", "start afresh without --resume");
    for (std::size_t k = 0; k < theta.size(); ++k) theta[k] = read_checkpoint_double(saved[k], checkpoint.file(), "/state/theta");
    log << state.at("log").get<std::string>();
    o.first_iteration = state.at("iteration").get<int>() + 1;
  }
  int done = o.first_iteration - 1;
  auto state = [&] {
    const std::string text = log.str();  // one copy of the log per save, not two
    nlohmann::json s = {{"iteration", done}, {"log", text.substr(text.find('\n') + 1)}};
    for (double x : theta) s["theta"].push_back(checkpoint_double(x));
    return s;
  };
  auto progress = progress_bar(a.progress);
  double total = 0;
  try {
    train_policy(m, structure, theta, o, [&](const TrainRecord& r) {
      log << r.iteration << "," << r.entropy << "," << r.entropy_se << "," << r.gradient_norm << "," << r.seconds << "\n";
      total += r.seconds;
      done = r.iteration;
      checkpoint.save(state);
      if (progress) progress(static_cast<double>(r.iteration) / o.iterations, "H " + std::to_string(r.entropy).substr(0, 6));
    });
  } catch (const Interrupted&) {
    checkpoint.save_interrupted(state, std::to_string(done) + " iterations");  // Ctrl-C: keep what was done
    throw;
  }
  checkpoint.save(state, true);
  finish_progress();
  write_file_whole(a.log, log.str(), "the log");
  write_file_whole(a.output, trained_policy_text(structure, m, theta, o), "the policy");
  if (!a.plot.empty()) plot_training(a, o);
  std::cerr << "apx train: " << o.iterations << " iterations in " << std::setprecision(3) << total << " s ("
            << (o.iterations ? 1000 * total / o.iterations : 0) << " ms each); policy " << a.output << ", log "
            << a.log << "\n";
}
}  // namespace

void add_train(CLI::App& app) {
  auto args = std::make_shared<TrainArgs>();
  auto* cmd = app.add_subcommand(
      "train",
      "the paper's policy gradient (Section IV): theta <- theta - eta * grad H, with the sampled estimate of M "
      "trajectories per iteration (doubles, uncertified) or the engine's gradient (--gradient exact, double "
      "enumeration). Writes the final policy (logits, exact decimals of the doubles) and a CSV log.");
  add_model_argument(cmd, args->model);
  add_table_option(cmd, "train", "memory", args->memory);
  add_horizon_option(cmd, args->horizon);
  add_table_option(cmd, "train", "samples", args->samples);
  add_table_option(cmd, "train", "step", args->step);
  add_table_option(cmd, "train", "iterations", args->iterations);
  add_table_option(cmd, "train", "seed", args->seed);
  add_table_option(cmd, "train", "gradient", args->gradient);
  cmd->add_option("--init", args->init, "uniform01 (default: logits uniform in [0,1)), zero, or a policy FILE (logits)");
  add_table_option(cmd, "train", "threads", args->threads);
  cmd->add_option("--output,-o", args->output, "final policy file (default apx-trained-policy.json)");
  cmd->add_option("--log", args->log, "CSV log: iteration,entropy,se,gradient_norm,seconds (default apx-train-log.csv)");
  add_log_base_option(cmd, args->log_base);
  add_progress_option(cmd, args->progress);
  cmd->add_option("--plot", args->plot, "write the convergence curve as PREFIX.png and PREFIX.svg (gnuplot)");
  cmd->add_option("--compare", args->compare, "with --plot: another run's CSV (iteration,estimate) on the same axes");
  cmd->add_option("--compare-title", args->compare_title, "legend of the --compare curve (default \"compared run\")");
  add_checkpoint_options(cmd, args->checkpoint, "iterations", " (the log's seconds column aside)");
  cmd->callback([args] {
    run_train(*args);
    throw CLI::RuntimeError(0);
  });
}

}  // namespace apx::cli

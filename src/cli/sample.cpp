// `apx sample MODEL POLICY --horizon T`: the paper's sampled estimator, batches as CSV.
#include <iomanip>
#include <iostream>

#include "apx/common/error.hpp"
#include "apx/sampling/sampler.hpp"
#include "cli.hpp"

namespace apx::cli {

void add_sample(CLI::App& app) {
  struct Args {
    std::string model, policy, horizon, log_base, generator;  // samples, seed, threads, log_base: table options
    int samples, batches = 1, threads;
    std::uint64_t seed;
  };
  auto args = std::make_shared<Args>();
  auto* cmd = app.add_subcommand("sample",
                                 "the paper's sampled estimator of H (double, uncertified): one CSV row per batch of M "
                                 "trajectories; identical for every thread count");
  add_model_argument(cmd, args->model);
  add_policy_argument(cmd, args->policy)->required();
  add_horizon_option(cmd, args->horizon);
  add_table_option(cmd, "sample", "samples", args->samples);
  cmd->add_option("--batches", args->batches, "independent batches (default 1)")->check(CLI::Range(1, 1000000));
  add_table_option(cmd, "sample", "seed", args->seed);
  add_table_option(cmd, "sample", "threads", args->threads);
  add_log_base_option(cmd, args->log_base);
  cmd->add_option("--generator", args->generator,
                  "draw the trajectories from this model instead (same observations and actions), while the posteriors "
                  "use MODEL: a mismatched estimator, for testing hypotheses about other implementations");
  cmd->callback([args] {
    Model m = load_model(args->model);
    Policy p = load_policy(args->policy, m);
    SamplerOptions o;
    o.horizon = parse_horizon(args->horizon);
    note_file_horizon(m, o.horizon);
    if (o.horizon > kMaxHorizon) throw WorkRefused("horizon over the limit of " + std::to_string(kMaxHorizon));
    o.samples = args->samples;
    o.threads = args->threads;
    o.gradient = false;
    o.log2 = args->log_base == "2";
    Sampler sampler(m, p);
    if (!args->generator.empty()) sampler.set_generator(load_model(args->generator));
    std::cout << "batch,samples,entropy,se\n" << std::setprecision(17);
    for (int b = 0; b < args->batches; ++b) {
      o.seed = args->seed + static_cast<std::uint64_t>(b);
      SampledEstimate e = sampler.estimate(o);
      std::cout << b << "," << e.samples << "," << e.entropy << "," << e.entropy_se << "\n";
    }
    throw CLI::RuntimeError(0);
  });
}

}  // namespace apx::cli

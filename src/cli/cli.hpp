// The command line: one file per command; shared option handling and output here.
#pragma once
#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>
#include <string>

#include "apx/engine/engine.hpp"
#include "apx/common/files.hpp"
#include "checkpoint.hpp"

namespace apx::cli {

// A library message (error.hpp's option references) in the CLI's terms: {max_work} as
// --max-work, {mode bounds} as --mode bounds.
std::string with_flags(const std::string& raw);

void add_exact(CLI::App& app);
// `apx man [COMMAND]` and `apx completion bash`, written from app's own declarations (manual.cpp)
void add_manual(CLI::App& app, const std::string& exit_codes);
std::string man_page(const CLI::App& root, const std::string& command, const std::string& exit_codes);
std::string bash_completion(const CLI::App& root);

// The options the commands share, declared once (name, help, check). `what` extends the
// help where a command reads the option its own way ("of the estimates", "default 1").
void add_model_argument(CLI::App* cmd, std::string& model);
CLI::Option* add_policy_argument(CLI::App* cmd, std::string& policy, const std::string& what = "");
CLI::Option* add_horizon_option(CLI::App* cmd, std::string& horizon);
void add_log_base_option(CLI::App* cmd, std::string& log_base, const std::string& what = "");
// --threads N in [min_threads, 4096]; the help says what threads do for this command.
void add_threads_option(CLI::App* cmd, int& threads, const std::string& help, int min_threads = 1);
void add_progress_option(CLI::App* cmd, std::string& progress);
// --max-seconds S: the user's wall-clock limit, enforced while running (default 0: none)
void add_max_seconds_option(CLI::App* cmd, double& max_seconds);
// --json, with what the command prints as JSON
void add_json_flag(CLI::App* cmd, bool& json, const std::string& help);
// --seed, with what the seed seeds
template <class Seed>
void add_seed_option(CLI::App* cmd, Seed& seed, const std::string& help) {
  cmd->add_option("--seed", seed, help);
}

// The shared option table's entry `name` of `command` (apx/common/options.hpp) on cmd: its flag, help
// and check from the table, and `value` set to the table's default, so that the CLI and Python
// declare it once (src/cli/options.cpp).
CLI::Option* add_table_option(CLI::App* cmd, const std::string& command, const std::string& name, int& value);
CLI::Option* add_table_option(CLI::App* cmd, const std::string& command, const std::string& name, std::uint64_t& value);
CLI::Option* add_table_option(CLI::App* cmd, const std::string& command, const std::string& name, double& value);
CLI::Option* add_table_option(CLI::App* cmd, const std::string& command, const std::string& name, std::string& value);
CLI::Option* add_table_option(CLI::App* cmd, const std::string& command, const std::string& name, bool& value);

// Strict option values: a horizon is digits only ("", "0x10", "1e3" are errors).
// `infinite`: "inf" is kInfiniteHorizon (apx exact's bounds at any horizon).
int parse_horizon(const std::string& text, bool infinite = false);
// "inf" for kInfiniteHorizon, else the number.
std::string horizon_text(int horizon);
// The same in JSON: the number, or the string "inf".
nlohmann::json horizon_json(int horizon);
// For an imported model, "note: imported model: file horizon ..." (file_horizon_text) on
// standard error: the commands whose standard output is a CSV or a fixed table say it there.
void note_file_horizon(const Model& m, int horizon);
CLI::Validator positive_finite();
// A finite number > 0; with zero_means_none, >= 0 (0: no limit).
CLI::Validator finite_number(bool zero_means_none);
// The engine's certified options for checking numbers from elsewhere: exact for rational
// policies, MPFI intervals otherwise, 128 bits, both cores.
EngineOptions certified_options(const Policy& p, const std::string& horizon, const std::string& log_base);
void add_prob(CLI::App& app);
void add_bench(CLI::App& app);
void add_verify(CLI::App& app);
void add_check_values(CLI::App& app);
void add_crosscheck(CLI::App& app);
// `apx crosscheck MODEL --trajectory FILE --curve CSV`: a published run's policies, each against
// its logged estimate (src/cli/crosscheck_run.cpp).
struct TrajectoryArgs {
  std::string file, curve, csv = "apx-crosscheck-run.csv", plot;
  std::string generator;  // draw the trajectories from this model; posteriors still use the model
  int samples = 20000, threads = 1;
  int certify_every = 0;  // certify H (bounds mode) for every N-th policy; 0: none
  int certify_merge_bits = 40;  // the bounds mode's merge grid for those (BoundsOptions::merge_bits)
  std::uint64_t seed = 1;
  double confidence = 0.99;
  CheckpointArgs checkpoint;  // the policies done
};
void add_trajectory_options(CLI::App* cmd, TrajectoryArgs& a);
int crosscheck_trajectory(const Model& m, const TrajectoryArgs& a, int horizon, bool log2);
void add_sample(CLI::App& app);
void add_gridworld(CLI::App& app);
void add_train(CLI::App& app);
void add_optimize(CLI::App& app);
void add_gap(CLI::App& app);
void add_beliefs(CLI::App& app);
void add_import(CLI::App& app);
void add_export(CLI::App& app);

// A progress bar with ETA on stderr, shown once a run passes one second (thread-safe).
ProgressFn progress_bar(const std::string& when);  // "auto" (when stderr is a terminal), "always", "never"
void finish_progress();

// Renders PREFIX.png and PREFIX.svg with gnuplot from `commands` (everything after the
// terminal and output lines); the script is written to PREFIX.gp and removed afterwards.
void render_gnuplot(const std::string& prefix, const std::string& commands);

nlohmann::json result_json(const EngineResult& r, const Model& m, const Policy& p);
// `note`: lines printed after the run's description (before H), each ending in a newline.
void print_summary(std::ostream& os, const EngineResult& r, const Model& m, const Policy& p, const std::string& mode,
                   int threads, const std::string& note = "");
std::string describe_arithmetic(const EngineResult& r);

// Over MPI ranks (ranks.hpp), after a run; collective, so every rank calls it: each rank's peak
// memory and seconds gathered on rank 0 beside the bytes exchanged per step, as JSON (null in
// one process), and as one line for the tables.
nlohmann::json ranks_report(const std::vector<std::uint64_t>& exchanged_per_step, double seconds);
std::string ranks_line(const nlohmann::json& report);

}  // namespace apx::cli

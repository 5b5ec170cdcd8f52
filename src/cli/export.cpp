// `apx export drn MODEL POLICY --horizon T [-o chain.drn]`: the process apx enumerates, for
// another model checker.
#include <iostream>

#include "apx/common/error.hpp"
#include "apx/model/export.hpp"
#include "cli.hpp"

namespace apx::cli {

void add_export(CLI::App& app) {
  struct Args {
    std::string model, policy, horizon, out;
    double max_states = 2e6;
  };
  auto args = std::make_shared<Args>();
  auto* exp = app.add_subcommand("export", "write apx's process in another tool's format (Storm DRN)");
  exp->require_subcommand(1);
  auto* cmd = exp->add_subcommand(
      "drn", "the finite-horizon product of model and policy as a Storm DRN Markov chain (DTMC): states "
             "(step, memory, state, last observation), labelled step_<t> and obs_<k>_<name> (the observation's index "
             "and name, every character but letters, digits and '_' written as '_': tiger-left is obs_0_tiger_left; "
             "a model where two observations' names give the same word is refused: rename one); exact fractions for a "
             "rational policy");
  add_model_argument(cmd, args->model);
  add_policy_argument(cmd, args->policy)->required();
  add_horizon_option(cmd, args->horizon);
  cmd->add_option("-o,--output", args->out, "write the chain here (whole or not at all); default stdout");
  cmd->add_option("--max-states", args->max_states, "refuse a product with more states than this (default 2e6)")
      ->check(CLI::Range(1.0, 1e9));
  cmd->callback([args] {
    const int T = parse_horizon(args->horizon);
    Model m = load_model(args->model);
    Policy p = load_policy(args->policy, m);
    DrnExportOptions o;
    o.horizon = T;
    o.max_states = static_cast<std::uint64_t>(args->max_states);
    DrnExportSummary summary;
    const std::string text = export_drn(m, p, o, summary);
    if (args->out.empty()) {
      std::cout << text;
    } else {
      write_file_whole(args->out, text, "the chain");
    }
    std::ostream& log = args->out.empty() ? std::cerr : std::cout;
    log << "DTMC with " << summary.states << " states and " << summary.transitions << " transitions, horizon " << T
        << (m.file_first_observe_step >= 0 ? " (imported model: " + file_horizon_text(m, T) + ")" : "") << ", "
        << (summary.exact ? "exact fractions" : "doubles (the policy's softmax rows: NOT exact)")
        << (args->out.empty() ? "" : ", written to " + args->out) << "\n";
  });
}

}  // namespace apx::cli

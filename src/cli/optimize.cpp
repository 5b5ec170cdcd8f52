// `apx optimize MODEL --horizon T`: the best observation-based policy, by backward induction.
#include <iomanip>
#include <iostream>
#include <sstream>
#include <nlohmann/json.hpp>

#include "apx/common/error.hpp"
#include "apx/engine/optimum.hpp"
#include "apx/runtime/ranks.hpp"
#include "checkpoint.hpp"
#include "cli.hpp"

namespace apx::cli {

namespace {
struct OptimizeArgs {
  std::string model, horizon, arithmetic, log_base, table = "apx-optimal-policy.json",
              policy_out, progress = "auto";
  bool json = false;
  double max_beliefs, max_policies = 2e4, max_seconds;  // max_beliefs, threads, ...: table options (add_table_option)
  int threads;
  std::vector<int> memories;
  CheckpointArgs checkpoint;
};

// The optimum's table and policy files, as asked.
void write_optimum_files(const OptimizeArgs& a, const Model& m, const OptimumOptions& o, const OptimumResult& r, bool has_table) {
  if (has_table && !a.table.empty()) {
    write_file_whole(a.table, optimal_policy_table(r, m).dump(1) + "\n", "the table");
  }
  if (!a.policy_out.empty() && r.policy.n_memory() == 0)
    std::cerr << "apx: note: no --policy-out file: a memory K = " << o.horizon
              << " policy has over 100000 memory states (the table lists the histories that occur)\n";
  if (r.policy.n_memory() > 0) {
    if (!a.policy_out.empty()) {
      nlohmann::json j = policy_to_json(r.policy, m);
      j["description"] = "an optimal deterministic policy from apx optimize, horizon " + std::to_string(o.horizon);
      write_file_whole(a.policy_out, j.dump(1) + "\n", "the policy");
    }
  }
}

void print_optimum_json(const Model& m, const OptimumOptions& o, const OptimumResult& r,
                        const std::vector<MemoryOptimum>& by_memory, const nlohmann::json& over_ranks) {
  nlohmann::json mem = nlohmann::json::array();
  for (const auto& b : by_memory)
    mem.push_back({{"memory", b.memory}, {"policies", b.policies}, {"best", {{"lower", b.best.lower}, {"upper", b.best.upper}}}});
  nlohmann::json j = {{"arithmetic", r.arithmetic},
                      {"certified", r.arithmetic != "double"},
                      {"log_base", o.log2 ? "2" : "e"},
                      {"horizon", horizon_json(o.horizon)},
                      {"optimum", {{"lower", r.optimum.lower}, {"upper", r.optimum.upper}}},
                      {"beliefs_per_step", r.beliefs_per_step},
                      {"last_step_evaluated", r.leaves},
                      {"ties", r.ties},
                      {"seconds", r.seconds}};
  if (m.file_first_observe_step >= 0) j["file_horizon"] = file_horizon_json(m, o.horizon);  // an imported model
  if (!by_memory.empty()) j["memory"] = mem;
  if (r.bounded_from >= 0) j["bounded_from"] = r.bounded_from;  // past what fits: bounds, not the optimum itself
  if (!over_ranks.is_null()) j["ranks"] = over_ranks;
  std::cout << j.dump(1) << "\n";
}

std::string bounded_text(int depth) {
  const std::string d = std::to_string(depth);
  return "bounds     NOT EXACT: past the horizon that fits, bounded from horizon " + d +
         ": below by the optimum of the genie's bound (it also reveals the class of S_{" + d +
         "+1}), above by the optimum at " + d + ", which the policy written out attains at every longer horizon "
         "(docs/horizon.md)\n\n";
}

void print_optimum_text(const OptimizeArgs& a, const Model& m, const OptimumOptions& o, const OptimumResult& r,
                        const std::vector<MemoryOptimum>& by_memory, const nlohmann::json& over_ranks, bool has_table) {
  std::cout << "model      " << m.file << ": " << m.n_states() << " states, " << m.n_obs() << " observations, "
            << m.n_actions() << " actions, |S0| = " << m.initial_support.size()
            << (m.action_dependent() ? "; transitions depend on the action (a general POMDP)" : "") << "\n"
            << "horizon    T=" << horizon_text(o.horizon) << "\n"
            << (m.file_first_observe_step >= 0 ? "imported   " + file_horizon_text(m, o.horizon) + "\n" : "")
            << "arithmetic "
            << (r.arithmetic == "exact"      ? "exact beliefs, certified logarithms (MPFI)"
                : r.arithmetic == "interval" ? "certified interval (doubles rounded down and up, own log bounds)"
                                             : "double (NOT certified)")
            << "\n"
            << "beliefs    ";
  const std::size_t steps = r.beliefs_per_step.size();  // a long run: its first 10 and last 3 steps
  for (std::size_t t = 0; t < steps; ++t) {
    if (steps > 16 && t == 10) std::cout << ", ... (" << steps - 13 << " steps)";
    if (steps > 16 && t >= 10 && t + 3 < steps) continue;
    std::cout << (t ? ", " : "") << r.beliefs_per_step[t];
  }
  const int built = r.bounded_from >= 0 ? r.bounded_from : o.horizon;
  if (r.arithmetic == "exact")
    std::cout << " (distinct, steps 0.." << built << ")\n";
  else
    std::cout << " (distinct, steps 0.." << built << "; step " << built << " counted by hash, its " << r.leaves
              << " beliefs evaluated unmerged)\n";
  std::cout << ranks_line(over_ranks)
            << "seconds    " << std::setprecision(3) << r.seconds << "\n\n"
            << (r.bounded_from >= 0 ? bounded_text(r.bounded_from) : "")
            << "min over all observation-based policies of H(S0 | Y_{0:" << horizon_text(o.horizon) << "}) in "
            << (o.log2 ? "bits" : "nats") << (r.bounded_from >= 0 ? " (bounds, not exact)" : "") << "\n  lower " << r.optimum.lower << "\n  upper " << r.optimum.upper << "\n";
  for (const auto& b : by_memory)
    std::cout << "\nbest deterministic policy with memory K=" << b.memory << " (" << b.policies
              << " policies, exact engine)\n  lower " << b.best.lower << "\n  upper " << b.best.upper << "\n";
  if (has_table && !a.table.empty()) std::cout << "\noptimal policy table: " << a.table << "\n";
}

void run_optimize(const OptimizeArgs& a) {
  Model m = load_model(a.model);
  OptimumOptions o;
  o.horizon = parse_horizon(a.horizon, true);
  o.arithmetic = a.arithmetic == "double" ? Arithmetic::Double
                 : a.arithmetic == "interval" ? Arithmetic::Interval
                                                  : Arithmetic::Exact;
  o.log2 = a.log_base == "2";
  o.max_beliefs = a.max_beliefs;
  o.max_seconds = a.max_seconds;
  o.threads = a.threads;
  o.progress = progress_bar(a.progress);
  OptimumRequest request;
  request.auto_arithmetic = a.arithmetic == "auto";
  request.on_note = [](const std::string& n) { std::cerr << "apx: note: " << with_flags(n) << "\n"; };
  if (ranks::size() > 1 && a.arithmetic != "interval" && a.arithmetic != "double")
    throw InputError("", "--arithmetic", "over MPI ranks the optimum is the interval or double induction, not " + a.arithmetic,
                     "add --arithmetic interval (certified) or --arithmetic double");
  // what the result depends on (not --threads or the budgets)
  if (!a.checkpoint.file.empty() && a.arithmetic == "exact")
    throw InputError("", "--checkpoint", "records the levels of the interval and double inductions, not the exact one",
                     "use --arithmetic interval (certified), or auto, which checkpoints when it runs the interval induction");
  if (o.horizon == kInfiniteHorizon && !a.checkpoint.file.empty())
    throw InputError("", "--checkpoint", "records the levels of one horizon; the infinite one is bounded from several",
                     "drop --checkpoint, or pass a finite --horizon");
  if (o.horizon == kInfiniteHorizon && !a.memories.empty())
    throw InputError("", "--memory", "searches policies with the exact engine, at a finite horizon", "pass a finite --horizon");
  LevelCheckpoints checkpoint(a.checkpoint, "optimize",
                              {{"model", fingerprint(model_to_json(m).dump())},
                               {"options", "horizon " + std::to_string(o.horizon) + ", arithmetic " + a.arithmetic +
                                               ", log base " + a.log_base}});
  o.checkpoint = checkpoint.engine();
  OptimumResult r;
  try {
    r = optimize_auto(m, o, request);
  } catch (const Interrupted&) {
    checkpoint.interrupted();
    throw;
  }
  finish_progress();
  for (const std::string& n : r.notes) request.on_note(n);
  const nlohmann::json over_ranks = ranks_report(r.exchanged_per_step, r.seconds);
  const bool has_table = r.policy.n_memory() > 0 || !r.table_rows.empty();
  write_optimum_files(a, m, o, r, has_table);
  std::vector<MemoryOptimum> by_memory;
  for (int K : a.memories) by_memory.push_back(best_deterministic_memory_policy(m, K, o.horizon, a.max_policies));
  if (a.json)
    print_optimum_json(m, o, r, by_memory, over_ranks);
  else
    print_optimum_text(a, m, o, r, by_memory, over_ranks, has_table);
}
}  // namespace

void add_optimize(CLI::App& app) {
  auto args = std::make_shared<OptimizeArgs>();
  auto* cmd = app.add_subcommand(
      "optimize",
      "the minimum of H(S0 | Y_{0:T}) over all observation-based policies, by backward induction over beliefs "
      "P(s0, s_t | history); writes an optimal deterministic policy");
  add_model_argument(cmd, args->model);
  add_horizon_option(cmd, args->horizon);
  add_json_flag(cmd, args->json, "print one JSON object");
  add_table_option(cmd, "optimize", "arithmetic", args->arithmetic);
  add_log_base_option(cmd, args->log_base);
  cmd->add_option("--table", args->table, "history-to-action table to write (default apx-optimal-policy.json)");
  cmd->add_option("--policy-out", args->policy_out, "also write the policy as apx-policy/1 (memory K = T, 0/1 probabilities)");
  add_table_option(cmd, "optimize", "max_beliefs", args->max_beliefs);
  add_max_seconds_option(cmd, args->max_seconds);
  cmd->add_option("--memory", args->memories,
                  "also the best deterministic policy with memory K (exhaustive, exact engine); repeat for several K")
      ->check(CLI::Range(0, 8));
  cmd->add_option("--max-policies", args->max_policies, "refuse --memory searches over this many policies (default 2e4)")
      ->check(positive_finite());
  add_table_option(cmd, "optimize", "threads", args->threads);
  add_progress_option(cmd, args->progress);
  add_checkpoint_options(cmd, args->checkpoint,
                         "levels of the interval or double induction (each pass's state, a fraction of the run's memory, beside "
                         "FILE in FILE.lower and FILE.upper)",
                         " (the seconds aside)", "after each level");
  cmd->callback([args] {
    run_optimize(*args);
    throw CLI::RuntimeError(0);
  });
}

}  // namespace apx::cli

// `apx exact MODEL POLICY --horizon T`: H(S0|Y), gradient and Hessian by enumeration.
#include <cmath>
#include <iostream>
#include <sstream>
#include <thread>

#include "apx/common/error.hpp"
#include "apx/runtime/ranks.hpp"
#include "apx/runtime/projection.hpp"
#include "checkpoint.hpp"
#include "cli.hpp"

namespace apx::cli {

namespace {
struct ExactArgs {
  std::string model, policy, derivatives = "score";
  std::string horizon;
  bool json = false, hessian, no_gradient = false, normalize = false, posterior = false;
  bool precision_given = false;  // --precision on the command line: auto arithmetic starts there
  std::string log_base, arithmetic, mode, progress = "auto";  // table options (apx/common/options.hpp): set by add_table_option
  int threads, precision = 128, merge_bits = 40;
  double max_work, width, max_memory_gib = 0, max_seconds, prune_mass = 0, gap;
  std::size_t max_rows = 10000;
  CheckpointArgs checkpoint;
};

nlohmann::json posterior_json(const Model& m, const std::vector<PosteriorRow>& table) {
  nlohmann::json rows = nlohmann::json::array();
  for (const auto& r : table) {
    nlohmann::json row;
    for (int a : r.actions) row["actions"].push_back(m.actions[a]);
    for (int o : r.observations) row["observations"].push_back(m.observations[o]);
    row["probability"] = r.probability.str();
    for (std::size_t k = 0; k < r.posterior.size(); ++k) row["posterior"][m.states[m.initial_support[k]]] = r.posterior[k].str();
    rows.push_back(row);
  }
  return rows;
}

}  // namespace

namespace {
// The engine's options from the command line (the arithmetic aside: auto mode's request says it).
EngineOptions exact_options(const ExactArgs& a) {
  EngineOptions o;
  o.horizon = parse_horizon(a.horizon, true);
  o.gap = a.gap;
  o.mode = a.mode == "tree" ? Mode::Tree : a.mode == "merged" ? Mode::Merged : a.mode == "bounds" ? Mode::Bounds : Mode::Auto;
  o.threads = a.threads > 0 ? a.threads : std::max(1u, std::thread::hardware_concurrency());
  o.precision_bits = a.precision;
  o.gradient = !a.no_gradient;
  o.hessian = a.hessian;
  o.log2 = a.log_base == "2";
  o.max_work = a.max_work;
  o.max_memory = a.max_memory_gib * 1073741824.0;
  o.max_seconds = a.max_seconds;
  o.prune_mass = a.prune_mass;
  o.merge_bits = a.merge_bits;
  o.derivatives = a.derivatives == "score" ? Derivatives::Score : Derivatives::Jets;
  o.progress = progress_bar(a.json && a.progress == "auto" ? "auto" : a.progress);
  return o;
}

void print_exact_json(const ExactArgs& a, const Model& m, const Policy& p, const AutoRun& run, const nlohmann::json& over_ranks,
                      const std::vector<PosteriorRow>& table) {
  const EngineResult& r = run.result;
  const PrecisionChoice& choice = run.choice;
  nlohmann::json j = result_json(r, m, p);
  j["mode"] = r.mode;
  if (!over_ranks.is_null()) j["ranks"] = over_ranks;
  if (run.planned) {
    const ModePlan& plan = run.plan;
    nlohmann::json pj = {{"mode", plan.mode == Mode::Tree ? "tree" : "merged"}, {"fits", plan.fits}};
    if (plan.probed)
      pj.update({{"probe_horizon", plan.probe_horizon},
                 {"projected_classes", plan.projected_classes},
                 {"projected_work_bytes", plan.projected_work},
                 {"estimated_seconds", plan.estimated_seconds}});
    j["plan"] = pj;
  }
  if (choice.chosen)
    j["precision_choice"] = {{"first_pass_width", choice.first_width},
                             {"target_width", a.width},
                             {"runs", choice.runs},
                             {"working_bits", r.working_bits}};
  if (a.posterior) j["posterior"] = posterior_json(m, table);
  std::cout << j.dump(1) << "\n";
}

void print_exact_text(const ExactArgs& a, const Model& m, const Policy& p, const AutoRun& run, const EngineOptions& o,
                      const nlohmann::json& over_ranks, const std::vector<PosteriorRow>& table) {
  const EngineResult& r = run.result;
  const PrecisionChoice& choice = run.choice;
  std::ostringstream note;
  if (choice.chosen)
    note << "precision  " << r.precision_bits << " bits (" << r.working_bits
         << " carried), chosen from a first pass in double intervals (H's width "
         << std::setprecision(3) << choice.first_width << " at 53 bits; --width " << a.width << ")"
         << (choice.runs > 1 ? ", " + std::to_string(choice.runs) + " interval runs" : "") << "\n";
  note << ranks_line(over_ranks);
  print_summary(std::cout, r, m, p, r.mode, o.threads, note.str());
  if (a.posterior) {
    std::cout << "\nposterior table (exact)\n";
    for (const auto& row : table) {
      std::cout << "  y =";
      for (std::size_t t = 0; t < row.actions.size(); ++t)
        std::cout << " (" << m.actions[row.actions[t]] << "," << m.observations[row.observations[t]] << ")";
      std::cout << "  P(y) = " << row.probability.str() << "  P(s0|y):";
      for (std::size_t k = 0; k < row.posterior.size(); ++k)
        std::cout << " " << m.states[m.initial_support[k]] << "=" << row.posterior[k].str();
      std::cout << "\n";
    }
  }
}

int run_exact(const ExactArgs& a) {
  Model m = load_model(a.model, LoadOptions{a.normalize});
  Policy p = load_policy(a.policy, m, a.normalize);
  EngineOptions o = exact_options(a);
  // The posterior table first: its refusals (irrational probabilities, --max-rows) come before
  // anything is printed, not after the whole run.
  std::vector<PosteriorRow> table;
  if (a.posterior && o.horizon == kInfiniteHorizon)
    throw InputError("", "--posterior", "lists every sequence, and at the infinite horizon they do not end", "pass a finite --horizon");
  if (a.posterior) table = posterior_table(m, p, o.horizon, a.max_rows);
  AutoRequest request;
  request.auto_arithmetic = a.arithmetic == "auto";
  if (!request.auto_arithmetic)
    o.arithmetic = a.arithmetic == "exact" ? Arithmetic::Exact : a.arithmetic == "interval" ? Arithmetic::Interval : Arithmetic::Double;
  request.width = a.width;
  request.given_precision = a.precision_given ? a.precision : 0;
  request.posterior = a.posterior;
  request.on_note = [](const std::string& n) { std::cerr << "apx: note: " << with_flags(n) << "\n"; };
  if (ranks::size() > 1 && o.mode != Mode::Bounds)
    throw InputError("", "--mode", "over MPI ranks H is computed by bounds mode alone, not by " + a.mode + " mode",
                     "add --mode bounds");
  // bounds mode's levels, checkpointed: what the result depends on (not --threads or the budgets)
  if (!a.checkpoint.file.empty() && (o.mode == Mode::Tree || o.mode == Mode::Merged))
    throw InputError("", "--checkpoint", "records the levels of bounds mode, not of " + a.mode + " mode",
                     "use --mode bounds (or auto, which checkpoints when it runs bounds mode)");
  LevelCheckpoints checkpoint(a.checkpoint, "exact",
                              {{"model", fingerprint(model_to_json(m).dump())},
                               {"policy", fingerprint(policy_to_json(p, m).dump())},
                               {"options", "horizon " + std::to_string(o.horizon) + ", arithmetic " + a.arithmetic + ", mode " +
                                               a.mode + ", merge bits " + std::to_string(a.merge_bits) + ", gradient " +
                                               (a.no_gradient ? "no" : "yes") + ", hessian " + (a.hessian ? "yes" : "no") +
                                               ", log base " + a.log_base}});
  o.checkpoint = checkpoint.engine();
  AutoRun run;
  try {
    run = evaluate_auto(m, p, o, request);
  } catch (const Interrupted&) {
    checkpoint.interrupted();
    throw;
  }
  finish_progress();
  const nlohmann::json over_ranks = ranks_report(run.result.exchanged_per_step, run.result.seconds);
  if (a.json)
    print_exact_json(a, m, p, run, over_ranks, table);
  else
    print_exact_text(a, m, p, run, o, over_ranks, table);
  return 0;
}
}  // namespace

void add_exact(CLI::App& app) {
  auto args = std::make_shared<ExactArgs>();
  auto* cmd = app.add_subcommand(
      "exact",
      "H(S0 | Y_{0:T}), its gradient and Hessian in the policy's logits, by exact enumeration (--mode bounds: H and the "
      "gradient at scale, certified by two passes in directed rounding). Y holds the actions as well as the "
      "observations, (a_0, o_0, ..., a_T, o_T): the entropy conditions on both (formats.md)");
  add_model_argument(cmd, args->model);
  add_policy_argument(cmd, args->policy)->required();
  add_horizon_option(cmd, args->horizon)
      ->description("horizon T >= 0: observations o_0..o_T; or inf. Past the horizon that fits, certified bounds on H (--gap)");
  add_json_flag(cmd, args->json, "print the formats.md JSON object only");
  add_table_option(cmd, "exact", "hessian", args->hessian);
  cmd->add_flag("--no-gradient", args->no_gradient, "compute H only (faster)");
  add_log_base_option(cmd, args->log_base);
  add_table_option(cmd, "exact", "arithmetic", args->arithmetic);
  add_table_option(cmd, "exact", "mode", args->mode);
  cmd->add_option("--derivatives", args->derivatives,
                  "score (default: the score identity, as bounds mode: scalar weights and visit counts) or jets (every "
                  "weight carries its derivatives and no identity of the paper is used: the independent reference apx "
                  "verify uses; far slower with the Hessian)")
      ->check(CLI::IsMember({"jets", "score"}));
  add_table_option(cmd, "exact", "threads", args->threads);
  cmd->add_option("--precision", args->precision,
                  "MPFI bits for logarithms and intervals (default: exact arithmetic 128; auto arithmetic chooses it from a "
                  "first pass in double intervals; <= 53: double intervals)")
      ->check(CLI::Range(2, 1 << 16))
      ->each([args](const std::string&) { args->precision_given = true; });
  add_table_option(cmd, "exact", "width", args->width);
  add_table_option(cmd, "exact", "max_work", args->max_work);
  add_table_option(cmd, "exact", "gap", args->gap);
  cmd->add_option("--max-memory", args->max_memory_gib, "memory budget in GiB for merged levels (default: 60% of the memory this process may use: RAM, or a lower ulimit -v or container limit)")
      ->check(positive_finite());
  cmd->add_option("--prune-mass", args->prune_mass,
                  "certified truncation (merged mode, interval or double arithmetic; exact refuses it): leave out the lightest classes, of total "
                  "probability at most this, and widen the enclosures by what they can contribute (default 0: off)")
      ->check(CLI::Range(0.0, 0.5));
  cmd->add_option("--merge-bits", args->merge_bits,
                  "bounds mode: beliefs agreeing on a 2^-B grid share a node (default 40; any B is sound, a smaller one is "
                  "faster with wider enclosures)")
      ->check(CLI::Range(1, 52));
  add_max_seconds_option(cmd, args->max_seconds);
  cmd->add_flag("--normalize", args->normalize, "renormalise rows that do not sum to 1 (with a warning)");
  cmd->add_flag("--posterior", args->posterior, "print the exact posterior table P(s0 | y) of every sequence");
  cmd->add_option("--max-rows", args->max_rows, "largest posterior table printed (default 10000)")->check(CLI::Range(1, 100000000));
  add_progress_option(cmd, args->progress);
  add_checkpoint_options(cmd, args->checkpoint,
                         "levels of bounds mode (each pass's state, a fraction of the run's memory, beside FILE in FILE.lower and "
                         "FILE.upper)",
                         " (the seconds aside)", "after each level");
  cmd->callback([args] { throw CLI::RuntimeError(run_exact(*args)); });
}

}  // namespace apx::cli

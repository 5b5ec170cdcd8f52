// `apx exact MODEL POLICY --horizon T`: H(S0|Y), gradient and Hessian by enumeration.
#include <cmath>
#include <iostream>
#include <sstream>
#include <thread>

#include "apx/error.hpp"
#include "apx/projection.hpp"
#include "cli.hpp"

namespace apx::cli {

namespace {
struct ExactArgs {
  std::string model, policy, derivatives = "score";
  std::string horizon;
  bool json = false, hessian = false, no_gradient = false, normalize = false, posterior = false;
  bool precision_given = false;  // --precision on the command line: auto arithmetic starts there
  std::string log_base = "2", arithmetic = "auto", mode = "auto", progress = "auto";
  int threads = 0, precision = 128, merge_bits = 40;
  double max_work = 5e6, width = 1e-25, max_memory_gib = 0, max_seconds = 1800, prune_mass = 0;
  std::size_t max_rows = 10000;
};

// The precision that should bring an interval run of width `width` at `bits` bits down to
// `target`: rounding widths scale as 2^-bits (measured: double intervals' 8.4e-15 predicted the
// width at 101 bits within a bit), so log2(width / target) more bits, and 2 to spare. MPFI
// carries a little more than asked (mpfi_working_bits), which only narrows the result.
int bits_for(double width, double target, int bits) {
  if (!(width < 1e300) || !(target > 0)) return 2 * std::max(bits, 64);  // no width to go by
  return bits + std::max(4, static_cast<int>(std::ceil(std::log2(width / target))) + 2);
}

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

EngineResult evaluate_to_width(const Model& m, const Policy& p, EngineOptions& o, double width, int given_precision,
                               PrecisionChoice& choice) {
  EngineResult r;
  // Without --precision, a first pass in double intervals (H alone) measures the width doubles
  // reach, and the precision follows from it (bits_for) instead of a guess.
  if (given_precision <= 0 && width < 1e-12 && o.prune_mass == 0) {
    EngineOptions first = o;  // a plan made before this, at 128 bits, is closer to the final run's cost
    first.precision_bits = 53;
    first.gradient = first.hessian = false;
    first.progress = {};
    const EngineResult f = evaluate(m, p, first);
    choice.chosen = true;
    choice.first_seconds = f.seconds;
    choice.first_width = f.entropy.width();
    o.precision_bits = choice.first_width <= width ? 53 : bits_for(choice.first_width, width, 53);
  }
  for (;;) {
    r = evaluate(m, p, o);
    ++choice.runs;
    // Pruning adds up to pruned mass x log|S0| that no precision removes: only the
    // arithmetic's share is chased, and only down to a thousandth of pruning's.
    const double pruning = r.pruned_mass * std::log(static_cast<double>(m.initial_support.size())) /
                           (o.log2 ? std::log(2.0) : 1.0);
    const double arithmetic_share = r.entropy.width() - pruning;
    if (arithmetic_share <= std::max(width, 1e-3 * pruning) || o.precision_bits >= 4096) break;
    const int next = given_precision > 0 && o.precision_bits <= 53 ? given_precision
                                                                 : bits_for(arithmetic_share, width, o.precision_bits);
    if (next <= o.precision_bits) {  // --precision 53 or less: double intervals were asked for, and they are done
      std::cerr << "apx: note: double intervals (--precision " << given_precision << ") give width " << r.entropy.width()
                << ", wider than --width " << width << "; a larger --precision narrows it\n";
      break;
    }
    o.precision_bits = next;
  }
  return r;
}

namespace {
int run_exact(const ExactArgs& a) {
  Model m = load_model(a.model, LoadOptions{a.normalize});
  Policy p = load_policy(a.policy, m, a.normalize);
  EngineOptions o;
  o.horizon = parse_horizon(a.horizon);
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
  // The posterior table first: its refusals (irrational probabilities, --max-rows) come before
  // anything is printed, not after the whole run.
  std::vector<PosteriorRow> table;
  if (a.posterior) table = posterior_table(m, p, o.horizon, a.max_rows);
  // The arithmetic the run starts in. Auto: the cheapest certified one that meets --width,
  // exact when the policy's probabilities are rational (and nothing is pruned), otherwise
  // double intervals when --width allows, then MPFI at rising precision (below).
  const bool auto_arithmetic = a.arithmetic == "auto";
  if (auto_arithmetic) {
    const bool exact = p.has_rational_probabilities() && a.prune_mass == 0;
    o.arithmetic = exact ? Arithmetic::Exact : Arithmetic::Interval;
    if (!exact && (a.width >= 1e-12 || a.prune_mass > 0)) o.precision_bits = 53;
  } else {
    o.arithmetic = a.arithmetic == "exact" ? Arithmetic::Exact : a.arithmetic == "interval" ? Arithmetic::Interval : Arithmetic::Double;
  }
  // Tree and merged runs are planned before they start (plan_mode): when projected past the
  // budget, auto mode runs bounds mode if nothing needs the others (the posterior table, pruning,
  // exact arithmetic asked for), and otherwise the probe refuses, naming what fits.
  if (o.mode != Mode::Bounds) {
    ModePlan plan = plan_mode(m, p, o);
    const bool bounds_ok = o.mode == Mode::Auto && !a.posterior && a.arithmetic != "exact" && a.prune_mass == 0;
    const std::string bounds_gives = bounds_mode_computes(a.hessian);
    if (!plan.fits && bounds_ok) {
      std::cerr << "apx: note: " << with_flags(plan.over) << "; running bounds mode instead (" << bounds_gives << ", "
                << (a.arithmetic == "double" ? "uncertified" : "certified, enclosures of about 1e-12") << ")\n";
      o.mode = Mode::Bounds;
    } else if (!plan.fits) {
      throw WorkRefused(plan_refusal(plan, a.posterior        ? "drop --posterior and use --mode bounds (" + bounds_gives + ")"
                                           : a.prune_mass > 0 ? "drop --prune-mass and use --mode bounds (" + bounds_gives + ")"
                                           : a.arithmetic == "double" ? "use --mode bounds (" + bounds_gives + ")"
                                                                      : "use --mode bounds --arithmetic interval (" + bounds_gives + ", certified)"));
    } else {
      o.mode = plan.mode;
      if (plan.projected_seconds > 60)
        std::cerr << "apx: note: " << (plan.mode == Mode::Tree ? "tree" : "merged") << " mode is projected to take about "
                  << seconds_text(plan.projected_seconds) << "; --mode bounds computes " << bounds_gives
                  << " far faster (certified, enclosures of about 1e-12)\n";
    }
  }
  EngineResult r;
  if (o.mode == Mode::Bounds && o.arithmetic == Arithmetic::Exact && auto_arithmetic) {
    o.arithmetic = Arithmetic::Interval;  // bounds mode is certified by directed rounding, never exact
  }
  PrecisionChoice choice;
  if (auto_arithmetic && o.mode != Mode::Bounds && o.arithmetic == Arithmetic::Interval) {
    r = evaluate_to_width(m, p, o, a.width, a.precision_given ? a.precision : 0, choice);
  } else {
    r = evaluate(m, p, o);
  }
  finish_progress();
  if (a.json) {
    nlohmann::json j = result_json(r, m, p);
    j["mode"] = r.mode;
    if (choice.chosen)
      j["precision_choice"] = {{"first_pass_width", choice.first_width},
                               {"target_width", a.width},
                               {"runs", choice.runs},
                               {"working_bits", r.working_bits}};
    if (a.posterior) j["posterior"] = posterior_json(m, table);
    std::cout << j.dump(1) << "\n";
  } else {
    std::ostringstream note;
    if (choice.chosen)
      note << "precision  " << r.precision_bits << " bits (" << r.working_bits
           << " carried), chosen from a first pass in double intervals (H's width "
           << std::setprecision(3) << choice.first_width << " at 53 bits; --width " << a.width << ")"
           << (choice.runs > 1 ? ", " + std::to_string(choice.runs) + " interval runs" : "") << "\n";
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
  return 0;
}
}  // namespace

void add_exact(CLI::App& app) {
  auto args = std::make_shared<ExactArgs>();
  auto* cmd = app.add_subcommand(
      "exact",
      "H(S0 | Y_{0:T}), its gradient and Hessian in the policy's logits, by exact enumeration (--mode bounds: H and the "
      "gradient at scale, certified by two passes in directed rounding)");
  add_model_argument(cmd, args->model);
  add_policy_argument(cmd, args->policy)->required();
  add_horizon_option(cmd, args->horizon);
  add_json_flag(cmd, args->json, "print the formats.md JSON object only");
  cmd->add_flag("--hessian", args->hessian, "also compute the Hessian");
  cmd->add_flag("--no-gradient", args->no_gradient, "compute H only (faster)");
  add_log_base_option(cmd, args->log_base);
  cmd->add_option("--arithmetic", args->arithmetic,
                  "auto (default: exact for rational policies, else interval), exact, interval (certified), double (uncertified)")
      ->check(CLI::IsMember({"auto", "exact", "interval", "double"}));
  cmd->add_option("--mode", args->mode,
                  "auto (default: tree for small runs, else merged, timed by short runs first; bounds when those are projected past --max-seconds and no posterior table or exact arithmetic is asked), merged (histories with proportional futures merge), tree (depth "
                  "first), bounds (H, the gradient and the Hessian; interval or double: two passes in doubles rounded down and up, enclosures of about 1e-12; fastest at scale)")
      ->check(CLI::IsMember({"auto", "tree", "merged", "bounds"}));
  cmd->add_option("--derivatives", args->derivatives,
                  "score (default: the score identity, as bounds mode: scalar weights and visit counts) or jets (every "
                  "weight carries its derivatives and no identity of the paper is used: the independent reference apx "
                  "verify uses; far slower with the Hessian)")
      ->check(CLI::IsMember({"jets", "score"}));
  add_threads_option(cmd, args->threads, "worker threads (default: every core)", 0);
  cmd->add_option("--precision", args->precision,
                  "MPFI bits for logarithms and intervals (default: exact arithmetic 128; auto arithmetic chooses it from a "
                  "first pass in double intervals; <= 53: double intervals)")
      ->check(CLI::Range(2, 1 << 16))
      ->each([args](const std::string&) { args->precision_given = true; });
  cmd->add_option("--width", args->width, "target width of the entropy enclosure for --arithmetic auto (default 1e-25)")
      ->check(positive_finite());
  cmd->add_option("--max-work", args->max_work, "refuse runs over this many node expansions or classes (default 5e6)")
      ->check(positive_finite());
  cmd->add_option("--max-memory", args->max_memory_gib, "memory budget in GiB for merged levels (default: 60% of RAM)")
      ->check(positive_finite());
  cmd->add_option("--prune-mass", args->prune_mass,
                  "certified truncation (merged mode, interval or double arithmetic; exact refuses it): leave out the lightest classes, of total "
                  "probability at most this, and widen the enclosures by what they can contribute (default 0: off)")
      ->check(CLI::Range(0.0, 0.5));
  cmd->add_option("--merge-bits", args->merge_bits,
                  "bounds mode: beliefs agreeing on a 2^-B grid share a node (default 40; any B is sound, a smaller one is "
                  "faster with wider enclosures)")
      ->check(CLI::Range(1, 52));
  cmd->add_option("--max-seconds", args->max_seconds, "refuse once the projected run time exceeds this (default 1800; auto mode projects it before the run)")
      ->check(positive_finite());
  cmd->add_flag("--normalize", args->normalize, "renormalise rows that do not sum to 1 (with a warning)");
  cmd->add_flag("--posterior", args->posterior, "print the exact posterior table P(s0 | y) of every sequence");
  cmd->add_option("--max-rows", args->max_rows, "largest posterior table printed (default 10000)")->check(CLI::Range(1, 100000000));
  add_progress_option(cmd, args->progress);
  cmd->callback([args] { throw CLI::RuntimeError(run_exact(*args)); });
}

}  // namespace apx::cli

// `apx gap MODEL`: the optimality gap. For T = 1..T_max, the certified global optimum (apx
// optimize, interval) beside the certified H of given policies and of the best of several random
// ones (engine, bounds mode); a Markdown table, a CSV and a gnuplot figure.
#include <functional>
#include <iomanip>
#include <iostream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "apx/common/error.hpp"
#include "apx/sampling/training.hpp"
#include "apx/engine/optimum.hpp"
#include "cli.hpp"

namespace apx::cli {

namespace {
// An enclosure as a checkpoint keeps it: its decimals, and its doubles bit for bit.
nlohmann::json checkpoint_enclosure(const Enclosure& e) {
  return {{"lower", e.lower}, {"upper", e.upper}, {"lo", checkpoint_double(e.lo)}, {"hi", checkpoint_double(e.hi)},
          {"width_up", checkpoint_double(e.width_up)}};
}

Enclosure enclosure_from_checkpoint(const nlohmann::json& j, const std::string& file) {
  if (!j.is_object() || !j.contains("lower") || !j["lower"].is_string() || !j.contains("upper") || !j["upper"].is_string() ||
      !j.contains("lo") || !j.contains("hi") || !j.contains("width_up"))
    throw InputError(file, "/state/rows", "holds a value that is not an enclosure", "start afresh without --resume");
  Enclosure e;
  e.lower = j["lower"].get<std::string>();
  e.upper = j["upper"].get<std::string>();
  e.lo = read_checkpoint_double(j["lo"], file, "/state/rows");
  e.hi = read_checkpoint_double(j["hi"], file, "/state/rows");
  e.width_up = read_checkpoint_double(j["width_up"], file, "/state/rows");
  return e;
}
}  // namespace

namespace {
struct GapArgs {
  std::string model, csv, plot, progress = "auto";
  std::vector<std::string> policies;
  int horizon_max = 10, random = 5, random_memory = 2, threads = 2;
  std::uint64_t seed = 1;
  bool json = false;
  CheckpointArgs checkpoint;
};

// One column of the table: the best of these policies per T.
struct GapColumn {
  std::string label;
  std::vector<Policy> policies;
};
struct GapCell {
  Enclosure value;
  int best = 0;  // index of the best random policy
};
// The table: the optimum per T, and each column's cell per T.
struct GapTable {
  std::vector<Enclosure> optimum;
  std::vector<std::vector<GapCell>> cells;
};

// The --policy columns, then the random one; `prints` gets each --policy's label=fingerprint.
std::vector<GapColumn> gap_columns(const GapArgs& a, const Model& m, std::string& prints) {
  std::vector<GapColumn> columns;
  for (const std::string& spec : a.policies) {
    const auto eq = spec.rfind('=');  // labels may hold '=' ("K=2"), paths rarely do
    if (eq == std::string::npos || eq == 0 || eq + 1 == spec.size())
      throw InputError("", "--policy", "\"" + spec + "\" is not LABEL=FILE", "pass e.g. --policy final=policy.json");
    columns.push_back({spec.substr(0, eq), {load_policy(spec.substr(eq + 1), m)}});
    prints += (prints.empty() ? "" : ", ") + columns.back().label + "=" + fingerprint(policy_to_json(columns.back().policies[0], m).dump());
  }
  if (a.random > 0) {
    GapColumn c{"best of " + std::to_string(a.random) + " random K=" + std::to_string(a.random_memory), {}};
    Policy structure = zero_logits_policy(m, a.random_memory);
    for (int i = 0; i < a.random; ++i)
      c.policies.push_back(logits_policy(structure, initial_logits_uniform01(structure.n_memory() * m.n_actions(), a.seed + i)));
    columns.push_back(std::move(c));
  }
  return columns;
}

// The rows a checkpoint recorded, into `table`.
void restore_gap(const nlohmann::json& state, const std::string& file, const GapArgs& a, std::size_t columns, GapTable& table) {
  if (!state.contains("rows") || !state["rows"].is_array() || state["rows"].size() > static_cast<std::size_t>(a.horizon_max))
    throw InputError(file, "/state/rows", "does not hold this run's horizons", "start afresh without --resume");
  for (const auto& row : state["rows"]) {
    if (!row.is_object() || !row.contains("columns") || !row["columns"].is_array() || row["columns"].size() != columns)
      throw InputError(file, "/state/rows", "holds a row of another table", "start afresh without --resume");
    table.optimum.push_back(enclosure_from_checkpoint(row.value("optimum", nlohmann::json()), file));
    for (std::size_t c = 0; c < columns; ++c)
      table.cells[c].push_back({enclosure_from_checkpoint(row["columns"][c].value("value", nlohmann::json()), file),
                                row["columns"][c].value("best", 0)});
  }
}

nlohmann::json gap_state(const GapTable& table) {
  nlohmann::json rows = nlohmann::json::array();
  for (std::size_t t = 0; t < table.optimum.size(); ++t) {
    nlohmann::json row = {{"optimum", checkpoint_enclosure(table.optimum[t])}, {"columns", nlohmann::json::array()}};
    for (const auto& col : table.cells) row["columns"].push_back({{"value", checkpoint_enclosure(col[t].value)}, {"best", col[t].best}});
    rows.push_back(row);
  }
  return nlohmann::json{{"rows", rows}};
}

// Horizon T's row: the certified optimum, and each column's best certified H (bounds mode).
void gap_row(const Model& m, const GapArgs& a, const std::vector<GapColumn>& columns, int T,
             const std::function<void(const std::string&)>& tick, GapTable& table) {
  tick("optimum T=" + std::to_string(T));
  OptimumOptions oo;
  oo.horizon = T;
  oo.arithmetic = Arithmetic::Interval;
  oo.threads = a.threads;
  Enclosure opt = optimize(m, oo).optimum;
  std::vector<GapCell> row;
  for (const GapColumn& column : columns) {
    GapCell best;
    for (std::size_t i = 0; i < column.policies.size(); ++i) {
      tick(column.label + " T=" + std::to_string(T));
      EngineOptions eo;
      eo.horizon = T;
      eo.arithmetic = Arithmetic::Interval;
      eo.mode = Mode::Bounds;
      eo.gradient = false;
      eo.threads = a.threads;
      eo.max_work = 5e7;
      Enclosure v = evaluate(m, column.policies[i], eo).entropy;
      if (i == 0 || v.hi < best.value.hi) best = {v, static_cast<int>(i)};
    }
    row.push_back(best);
  }
  // the horizon is recorded whole, or not at all
  table.optimum.push_back(opt);
  for (std::size_t c = 0; c < columns.size(); ++c) table.cells[c].push_back(row[c]);
}

void write_gap_csv(const GapArgs& a, const std::vector<GapColumn>& columns, const GapTable& table) {
  std::ostringstream f;
  f << "horizon,optimum_lower,optimum_upper";
  for (const auto& c : columns) f << ",\"" << c.label << " lower\",\"" << c.label << " upper\"";
  f << "\n";
  for (int T = 1; T <= a.horizon_max; ++T) {
    f << T << "," << table.optimum[T - 1].lower << "," << table.optimum[T - 1].upper;
    for (const auto& col : table.cells) f << "," << col[T - 1].value.lower << "," << col[T - 1].value.upper;
    f << "\n";
  }
  write_file_whole(a.csv, f.str(), "the CSV");
}

void print_gap_json(const GapArgs& a, const std::vector<GapColumn>& columns, const GapTable& table) {
  nlohmann::json rows = nlohmann::json::array();
  for (int T = 1; T <= a.horizon_max; ++T) {
    nlohmann::json row = {{"horizon", T}, {"optimum", {{"lower", table.optimum[T - 1].lower}, {"upper", table.optimum[T - 1].upper}}}};
    for (std::size_t c = 0; c < columns.size(); ++c) {
      row[columns[c].label] = {{"lower", table.cells[c][T - 1].value.lower}, {"upper", table.cells[c][T - 1].value.upper}};
      if (columns[c].policies.size() > 1) row[columns[c].label]["best_seed"] = a.seed + table.cells[c][T - 1].best;
    }
    rows.push_back(row);
  }
  std::cout << nlohmann::json{{"arithmetic", "interval"}, {"certified", true}, {"log_base", "2"}, {"rows", rows}}.dump(1) << "\n";
}

void print_gap_table(const GapArgs& a, const std::vector<GapColumn>& columns, const GapTable& table) {
  std::cout << "All values certified (interval arithmetic; optimum: apx optimize; policies: engine, bounds mode), "
               "H(S0 | Y_{0:T}) in bits, shown as the lower end to 6 decimals\n\n| T | global optimum |";
  for (const auto& c : columns) std::cout << " " << c.label << " |";
  std::cout << "\n|---|---|";
  for (std::size_t c = 0; c < columns.size(); ++c) std::cout << "---|";
  std::cout << "\n" << std::fixed << std::setprecision(6);
  for (int T = 1; T <= a.horizon_max; ++T) {
    std::cout << "| " << T << " | " << table.optimum[T - 1].lo << " |";
    for (const auto& col : table.cells) std::cout << " " << col[T - 1].value.lo << " |";
    std::cout << "\n";
  }
  std::cout.unsetf(std::ios::floatfield);
}

void plot_gap(const GapArgs& a, const Model& m, const std::vector<GapColumn>& columns) {
  std::ostringstream g;
  // Curves that nearly coincide (two trained policies) stay visible: each its own point
  // type, dash pattern and size, the later ones drawn thinner on top.
  g << "set datafile separator ','\nset key top right\nset grid\nset xlabel 'horizon T'\n"
    << "set ylabel 'H(S0 | Y_{0:T}) (bits, certified)'\nset title 'optimality gap: " << m.name << "'\n"
    << "plot '" << a.csv << "' every ::1 using 1:2 with linespoints lw 2 pt 7 title 'global optimum'";
  for (std::size_t c = 0; c < columns.size(); ++c)
    g << ", \\\n     '' every ::1 using 1:" << 4 + 2 * c << " with linespoints lw " << (c == 0 ? 4 : 1.5) << " dt " << c + 1
      << " pt " << 4 + 2 * c << " ps " << (c == 0 ? 2.0 : 1.2) << " title '" << columns[c].label << "'";
  g << "\n";
  render_gnuplot(a.plot, g.str());
}

void run_gap(const GapArgs& a) {
  if (!a.plot.empty() && a.csv.empty()) throw InputError("", "--plot", "the figure is drawn from the CSV", "add --csv FILE");
  Model m = load_model(a.model);
  note_file_horizon(m, a.horizon_max);
  // the outputs are written whole at the end; whether they can be is checked now
  if (!a.csv.empty()) check_writable(a.csv, "the CSV");
  std::string policy_prints;  // label=fingerprint of each --policy, for the checkpoint
  const std::vector<GapColumn> columns = gap_columns(a, m, policy_prints);
  auto progress = progress_bar(a.progress);
  int runs_per_horizon = 1;
  for (const auto& c : columns) runs_per_horizon += static_cast<int>(c.policies.size());
  const int total_runs = a.horizon_max * runs_per_horizon;
  int done = 0;
  auto tick = [&](const std::string& what) {
    if (progress) progress(static_cast<double>(done++) / total_runs, what);
  };
  GapTable table;
  table.cells.resize(columns.size());
  // what the rows depend on (not --threads: the values do not; not the outputs)
  Checkpoint checkpoint(a.checkpoint, "gap",
                        {{"model", fingerprint(model_to_json(m).dump())},
                         {"policies", policy_prints.empty() ? "none" : policy_prints},
                         {"options", "horizon max " + std::to_string(a.horizon_max) + ", random " + std::to_string(a.random) +
                                         ", random memory " + std::to_string(a.random_memory) + ", seed " + std::to_string(a.seed)}});
  if (const nlohmann::json& state = checkpoint.state(); !state.is_null()) {
    restore_gap(state, checkpoint.file(), a, columns.size(), table);
    done = static_cast<int>(table.optimum.size()) * runs_per_horizon;
  }
  auto state = [&] { return gap_state(table); };
  try {
    for (int T = static_cast<int>(table.optimum.size()) + 1; T <= a.horizon_max; ++T) {
      gap_row(m, a, columns, T, tick, table);
      checkpoint.save(state, true);  // a horizon takes long enough that each is worth recording
    }
  } catch (const Interrupted&) {
    checkpoint.save_interrupted(state, std::to_string(table.optimum.size()) + " of " + std::to_string(a.horizon_max) + " horizons");
    throw;
  }
  finish_progress();
  if (!a.csv.empty()) write_gap_csv(a, columns, table);
  if (a.json)
    print_gap_json(a, columns, table);
  else
    print_gap_table(a, columns, table);
  if (!a.plot.empty()) plot_gap(a, m, columns);
}
}  // namespace

void add_gap(CLI::App& app) {
  auto args = std::make_shared<GapArgs>();
  auto* cmd = app.add_subcommand(
      "gap",
      "the optimality gap: the certified optimum over all observation-based policies beside the certified H of "
      "given policies and of the best of several random ones, for T = 1..T_max");
  add_model_argument(cmd, args->model);
  cmd->add_option("--horizon-max", args->horizon_max, "largest horizon (default 10)")->check(CLI::Range(1, 64));
  cmd->add_option("--policy", args->policies, "LABEL=FILE: a policy to compare (repeat for several; the last = splits)");
  cmd->add_option("--random", args->random, "random policies (logits uniform in [0, 1)) of which the best is shown (default 5; 0: none)")
      ->check(CLI::Range(0, 1000));
  cmd->add_option("--random-memory", args->random_memory, "memory K of the random policies (default 2)")->check(CLI::Range(0, 8));
  add_seed_option(cmd, args->seed, "seed of the first random policy (the i-th uses seed + i; default 1)");
  cmd->add_option("--csv", args->csv, "also write the table as CSV (lower and upper ends)");
  cmd->add_option("--plot", args->plot, "render PREFIX.png and PREFIX.svg with gnuplot (needs --csv)");
  add_threads_option(cmd, args->threads, "2: each certification runs its lower and upper pass side by side (default 2)");
  add_json_flag(cmd, args->json, "print one JSON object instead of the table");
  add_progress_option(cmd, args->progress);
  add_checkpoint_options(cmd, args->checkpoint, "horizons");
  cmd->callback([args] {
    run_gap(*args);
    throw CLI::RuntimeError(0);
  });
}

}  // namespace apx::cli

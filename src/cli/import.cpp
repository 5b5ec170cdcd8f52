// `apx import pomdp|drn FILE [-o model.json]`: other tools' POMDP files as apx-model/1.
#include <filesystem>
#include <iostream>

#include "apx/common/error.hpp"
#include "apx/model/importers.hpp"
#include "apx/common/options.hpp"
#include "cli.hpp"

namespace apx::cli {

namespace {
struct ImportArgs {
  std::string file, out, rationalize, missing_actions = "stay";
  bool normalize, json = false;  // rationalize, normalize: table options
};

void run_import(const ImportArgs& a, bool drn) {
  ImportOptions options;
  if (!a.rationalize.empty()) {
    apx::options::check("import", "rationalize", a.rationalize);  // the CLI's check did this already
    options.rationalize = *parse_rational(a.rationalize);
  }
  options.normalize = a.normalize;
  options.missing_actions = a.missing_actions;
  ImportReport report;
  Model m = drn ? import_drn(a.file, options, report) : import_cassandra(a.file, options, report);
  nlohmann::json j = model_to_json(m);
  j["name"] = std::filesystem::path(a.file).stem().string();
  const std::string horizon = report.first_observe_step == 0 ? "2T" : "2T-1";
  j["description"] = "imported by apx import " + std::string(drn ? "drn" : "pomdp") + " from " +
                     std::filesystem::path(a.file).filename().string() + ": each step of the file is two apx steps (" +
                     (drn ? "observe the state, then act" : "act, then observe the new state") +
                     "), so the file's horizon T is apx's --horizon " + horizon + "; the observation '" +
                     m.observations.back() + "' marks the act steps";
  j["metadata"] = {{"imported_from", std::filesystem::path(a.file).filename().string()},
                   {"format", drn ? "storm-drn" : "cassandra-pomdp"},
                   {"file_states", report.file_states},
                   {"file_actions", report.file_actions},
                   {"file_observations", report.file_observations},
                   {"apx_steps_per_file_step", 2},
                   {"file_horizon_T_is_apx_horizon", horizon},
                   {"notes", report.notes},
                   {"largest_change", report.largest_change.str()}};
  const std::string text = j.dump(1) + "\n";
  std::ostream& log = a.out.empty() ? std::cerr : std::cout;
  if (!a.out.empty()) write_file_whole(a.out, text, "the model");
  if (a.json && a.out.empty()) {
    std::cout << text;
    return;
  }
  if (a.out.empty()) std::cout << text;
  log << "imported " << a.file << ": " << report.file_states << " states, " << report.file_actions << " actions, "
      << report.file_observations << " observations -> " << m.n_states() << " apx states ("
      << (m.action_dependent() ? "transitions depend on the action" : "one transition matrix") << "), " << m.n_obs()
      << " observations with '" << m.observations.back() << "'\n";
  for (const auto& n : report.notes) log << "note: " << with_flags(n) << "\n";
  // the exact change, when short, with a decimal beside it (a raw 67-digit fraction tells nobody its size)
  const std::string exact = report.largest_change.str();
  log << "largest change to a number, from the file's exact decimal: "
      << (exact.size() <= 24 ? exact + " exactly"
                             : "(an exact fraction of " + std::to_string(exact.size()) + " characters)")
      << (report.largest_change == 0 ? "" : ", about " + three_digits(report.largest_change) + " (3 digits, rounded)")
      << (report.largest_change_at.empty() ? "" : " (at " + with_flags(report.largest_change_at) + ")")
      << (options.rationalize || options.normalize ? "" : " (every decimal read exactly)") << "\n";
  if (!a.out.empty()) log << "wrote " << a.out << "\n";
}

void add_format(CLI::App* import, const std::string& name, const std::string& help, bool drn) {
  auto args = std::make_shared<ImportArgs>();
  auto* cmd = import->add_subcommand(name, help);
  cmd->add_option("file", args->file, drn ? "the DRN file (Storm's explicit format, @type: POMDP)" : "the .pomdp file (Cassandra's format)")
      ->required();
  cmd->add_option("-o,--output", args->out, "write the apx-model/1 file here (whole or not at all); without it the model goes to stdout");
  add_table_option(cmd, "import", "rationalize", args->rationalize);
  add_table_option(cmd, "import", "normalize", args->normalize);
  if (drn)
    cmd->add_option("--missing-actions", args->missing_actions,
                    "an action some states offer and this one does not: stay (a self-loop there, with a note; default) "
                    "or refuse (an error)")
        ->check(CLI::IsMember({"stay", "refuse"}));
  add_json_flag(cmd, args->json, "print only the model JSON (no summary), when there is no -o");
  cmd->callback([args, drn] { run_import(*args, drn); });
}
}  // namespace

void add_import(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "import", "read a POMDP from another tool's file (Cassandra .pomdp, Storm DRN) into apx-model/1, mapped exactly");
  cmd->require_subcommand(1);
  add_format(cmd, "pomdp", "import a Cassandra .pomdp file (pomdp-solve's format: tiger, 1d, concert, ...)", false);
  add_format(cmd, "drn", "import a Storm DRN file of a POMDP (one observation per state)", true);
}

}  // namespace apx::cli

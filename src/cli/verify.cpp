// `apx verify`: the claim catalogue of proofs/, checked on the embedded and random cases.
#include <algorithm>
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <sstream>

#include "apx/claims/claims.hpp"
#include "apx/common/error.hpp"
#include "cli.hpp"

namespace apx::cli {

namespace {
struct VerifyArgs {
  bool json = false;
  std::uint64_t seed;  // these and classes: table options (add_table_option)
  int cases, general_cases, max_horizon;
  std::string classes, claims, models = "models", write, report = "apx-verify-report.md", fail_on;
};

CatalogueOptions catalogue_options(const VerifyArgs& a) {
  CatalogueOptions o;
  o.models_dir = a.models;
  o.seed = a.seed;
  o.cases = a.cases;
  o.general_cases = a.general_cases;
  o.max_horizon = a.max_horizon;
  o.paper = a.classes != "general";
  o.general = a.classes != "paper";
  std::stringstream ss(a.claims);
  for (std::string id; std::getline(ss, id, ',');) o.ids.push_back(id);
  if (!a.json)
    o.on_claim = [](const std::string& id, bool general) {
      std::cerr << "checking " << id << (general ? " on general POMDPs" : "") << " ...\n";
    };
  return o;
}

nlohmann::json claim_json(const ClaimResult& r) {
  return {{"id", r.id},
          {"class", class_name(r.general)},
          {"statement", r.statement},
          {"verdict", verdict_name(r.verdict)},
          {"arithmetic", r.arithmetic},
          {"cases", r.cases},
          {"comparisons", r.comparisons},
          {"deviation", {{"lower", r.deviation_lower}, {"upper", r.deviation_upper}}},
          {"counterexample", r.counterexample},
          {"evidence", r.evidence}};
}

// A refuted claim's counterexample as DIR/ID.json (re-runnable cases only: a model, a policy, a
// horizon; the experiment's run is in the evidence).
void write_counterexample(const std::string& dir, const CatalogueEntry& entry) {
  const ClaimResult& r = entry.result;
  if (r.verdict != Verdict::Refuted || !r.counterexample.contains("policy")) return;
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) throw InputError(dir, "", "cannot create the folder for --write: " + ec.message(), "check the path");
  nlohmann::json ce = r.counterexample;
  ce["claim"] = r.id;
  ce["class"] = class_name(r.general);
  ce["equation"] = entry.equation;
  write_file_whole(dir + "/" + r.id + (r.general ? ".general" : "") + ".json", ce.dump(1) + "\n", "the counterexample");
}

// The Markdown report: the cases checked, the verdict table, each counterexample.
void write_verify_report(const VerifyArgs& a, const CatalogueOptions& o, const std::vector<ClaimResult>& results) {
  std::ostringstream md;
  md << "# apx verify: the paper's claims, checked as printed\n\n"
     << "Cases of the paper's class (class `paper`, one transition matrix): the models in `" << a.models << "` and "
     << (o.paper ? a.cases : 0) << " random cases. Cases of general POMDPs (class `general`, transitions that depend "
     << "on the action), for the claims whose statement carries over: the general models in `" << a.models << "` and "
     << (o.general ? a.general_cases : 0) << " random cases. Seed " << a.seed << ", horizons up to " << a.max_horizon
     << ".\n\n| id | class | statement | verdict | evidence |\n|---|---|---|---|---|\n";
  auto cell = [](std::string t) {  // a '|' inside a cell would end it
    for (std::size_t i = t.find('|'); i != std::string::npos; i = t.find('|', i + 2)) t.replace(i, 1, "\\|");
    return t;
  };
  for (const auto& r : results)
    md << "| " << r.id << " | " << class_name(r.general) << " | " << cell(r.statement) << " | " << verdict_name(r.verdict) << " | "
       << cell(r.evidence) << " |\n";
  for (const auto& r : results) {
    if (r.verdict != Verdict::Refuted || !r.counterexample.is_object()) continue;
    // the identifying keys where the counterexample has them (a run's record has others)
    nlohmann::json shown = nlohmann::json::object();
    for (const char* key : {"case", "horizon", "where", "lhs", "rhs"})
      if (r.counterexample.contains(key)) shown[key] = r.counterexample.at(key);
    if (!shown.contains("case")) shown = r.counterexample;
    md << "\n## " << r.id << (r.general ? " (general POMDPs)" : "") << ": counterexample\n\n```json\n" << shown.dump(1) << "\n```\n";
  }
  write_file_whole(a.report, md.str(), "the report");
}

// The verdicts; the exit status --fail-on asks for.
int run_verify(const VerifyArgs& a) {
  const CatalogueOptions o = catalogue_options(a);
  nlohmann::json out = {{"claims", nlohmann::json::array()}};
  std::vector<ClaimResult> results;
  if (!a.report.empty()) check_writable(a.report, "the report");  // before the run, not after
  for (const auto& entry : run_catalogue(o)) {
    out["claims"].push_back(claim_json(entry.result));
    if (!a.write.empty()) write_counterexample(a.write, entry);
    results.push_back(entry.result);
  }
  if (!a.report.empty()) write_verify_report(a, o, results);
  if (a.json) {
    std::cout << out.dump(1) << "\n";
  } else {
    std::cout << std::left << std::setw(16) << "id" << std::setw(9) << "class" << std::setw(13) << "verdict" << "evidence\n";
    for (const auto& r : results)
      std::cout << std::setw(16) << r.id << std::setw(9) << class_name(r.general) << std::setw(13) << verdict_name(r.verdict)
                << r.evidence << "\n";
  }
  bool fails = false;
  for (const auto& r : results)
    fails = fails || (!a.fail_on.empty() && r.verdict == Verdict::Refuted) ||
            (a.fail_on == "inconclusive" && r.verdict == Verdict::Inconclusive);
  return fails ? 1 : 0;
}
}  // namespace

void add_verify(CLI::App& app) {
  auto args = std::make_shared<VerifyArgs>();
  auto* cmd = app.add_subcommand(
      "verify",
      "check every claim of the paper exactly as printed (../shared/paper/claims.md): verdict table, JSON, report");
  add_json_flag(cmd, args->json, "print {\"claims\": [...]} only");
  add_table_option(cmd, "verify", "seed", args->seed);
  add_table_option(cmd, "verify", "cases", args->cases);
  add_table_option(cmd, "verify", "general_cases", args->general_cases);
  add_table_option(cmd, "verify", "model_class", args->classes);
  add_table_option(cmd, "verify", "max_horizon", args->max_horizon);
  cmd->add_option("--claims", args->claims, "comma-separated claim ids (default: all)");
  cmd->add_option("--models", args->models, "folder of embedded models with their -policy.json files (default models)");
  cmd->add_option("--write-counterexamples", args->write, "save each refuted claim's counterexample as DIR/ID.json");
  cmd->add_option("--fail-on", args->fail_on,
                  "exit 1 when some claim is REFUTED (refuted) or is not HOLDS (inconclusive: refuted or "
                  "inconclusive); without it verify exits 0 whatever the verdicts, since a refuted claim is a finding, "
                  "not a failure of apx")
      ->check(CLI::IsMember({"refuted", "inconclusive"}));
  cmd->add_option("--report", args->report, "Markdown report to write (default apx-verify-report.md; \"\" for none)");
  cmd->callback([args] { throw CLI::RuntimeError(run_verify(*args)); });
}

}  // namespace apx::cli

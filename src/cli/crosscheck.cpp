// `apx crosscheck MODEL POLICY --horizon T --estimates FILE`: entropy estimates produced
// elsewhere (one independent estimate per CSV row) against apx's certified exact value.
#include <cmath>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <sstream>

#include "apx/common/error.hpp"
#include "apx/sampling/sampler.hpp"
#include "cli.hpp"

namespace apx::cli {

namespace {
std::vector<std::string> split_csv(const std::string& line) {
  std::vector<std::string> out(1);
  for (char c : line) {
    if (c == ',')
      out.emplace_back();
    else if (c != '\r' && c != ' ' && c != '"')
      out.back() += c;
  }
  return out;
}
}  // namespace

namespace {
struct CrosscheckArgs {
  std::string model, policy, estimates, horizon, log_base = "2";
  TrajectoryArgs trajectory;
  double confidence = 0.99;
  bool json = false;
};

// The estimates of a CSV: its "entropy" column, and its "se" column where it has one.
void read_estimates(const std::string& file, std::vector<double>& x, std::vector<double>& se) {
  std::ifstream in(file);
  if (!in) throw InputError(file, "", "cannot open the file", "check the path");
  std::string line;
  if (!std::getline(in, line)) throw InputError(file, "line 1", "empty file", "give a header line");
  auto header = split_csv(line);
  int col = -1, se_col = -1;
  for (std::size_t i = 0; i < header.size(); ++i) {
    if (header[i] == "entropy") col = static_cast<int>(i);
    if (header[i] == "se") se_col = static_cast<int>(i);
  }
  if (col < 0) throw InputError(file, "line 1", "no \"entropy\" column", "name the estimates' column entropy");
  for (int n = 2; std::getline(in, line); ++n) {
    if (line.empty()) continue;
    auto cells = split_csv(line);
    auto cell = [&](int c, const char* what) {
      if (c >= static_cast<int>(cells.size()))
        throw InputError(file, "line " + std::to_string(n), std::string("no ") + what + " value");
      auto q = parse_rational(cells[c]);
      if (!q)
        throw InputError(file, "line " + std::to_string(n), "\"" + excerpt(cells[c]) + "\" is not a number");
      return q->convert_to<double>();
    };
    x.push_back(cell(col, "entropy"));
    if (se_col >= 0) se.push_back(cell(se_col, "se"));
  }
  if (x.empty()) throw InputError(file, "", "no estimates", "give one row per estimate");
  if (x.size() == 1 && se.empty())
    throw InputError(file, "", "one estimate without an \"se\" column", "give several rows or an se column");
}

int run_crosscheck(const CrosscheckArgs& a) {
  Model m = load_model(a.model);
  note_file_horizon(m, parse_horizon(a.horizon));
  if (!a.trajectory.file.empty()) {
    if (!a.policy.empty() || !a.estimates.empty())
      throw InputError("", "--trajectory", "takes no POLICY and no --estimates", "drop them, or drop --trajectory");
    return crosscheck_trajectory(m, a.trajectory, parse_horizon(a.horizon), a.log_base == "2");
  }
  if (a.policy.empty() || a.estimates.empty())
    throw InputError("", "--estimates", "needs a POLICY and --estimates FILE (or --trajectory)", "see apx crosscheck --help");
  Policy p = load_policy(a.policy, m);
  std::vector<double> x, se;
  read_estimates(a.estimates, x, se);
  EngineOptions o = certified_options(p, a.horizon, a.log_base);
  o.gradient = false;
  EngineResult r = evaluate(m, p, o);
  const double exact = 0.5 * (r.entropy.lo + r.entropy.hi);
  double mean = 0;
  for (double v : x) mean += v;
  mean /= static_cast<double>(x.size());
  double stderr_mean;
  if (x.size() > 1) {
    double var = 0;
    for (double v : x) var += (v - mean) * (v - mean);
    var /= static_cast<double>(x.size() - 1);
    stderr_mean = std::sqrt(var / static_cast<double>(x.size()));
  } else {
    stderr_mean = se[0];
  }
  const double z = stderr_mean > 0 ? (mean - exact) / stderr_mean : (mean == exact ? 0 : INFINITY);
  const double zc = two_sided_normal_quantile(1 - a.confidence);
  const bool consistent = std::abs(z) <= zc;
  if (a.json) {
    std::cout << nlohmann::json{{"exact", {{"lower", r.entropy.lower}, {"upper", r.entropy.upper}, {"arithmetic", r.arithmetic}}},
                                {"estimates", x.size()},
                                {"mean", mean},
                                {"standard_error", stderr_mean},
                                {"bias", mean - exact},
                                {"z", z},
                                {"confidence", a.confidence},
                                {"consistent", consistent}}
                     .dump(1)
              << "\n";
  } else {
    std::cout << std::setprecision(10) << "exact H        [" << r.entropy.lower << ", " << r.entropy.upper << "] ("
              << describe_arithmetic(r) << ")\n"
              << "estimates      " << x.size() << " (sampled, double)\n"
              << "mean           " << mean << "  standard error " << stderr_mean << "\n"
              << "bias           " << mean - exact << "\n"
              << "z              " << z << "  (|z| <= " << zc << " at confidence " << a.confidence << ")\n"
              << (consistent ? "CONSISTENT" : "INCONSISTENT") << " with the exact value\n";
  }
  return consistent ? 0 : 1;
}
}  // namespace

void add_crosscheck(CLI::App& app) {
  auto args = std::make_shared<CrosscheckArgs>();
  auto* cmd = app.add_subcommand(
      "crosscheck",
      "are sampled entropy estimates (a CSV with an \"entropy\" column, one independent estimate per row, and "
      "optionally an \"se\" column) consistent with the exact value?");
  add_model_argument(cmd, args->model);
  add_policy_argument(cmd, args->policy, "not with --trajectory");
  add_horizon_option(cmd, args->horizon);
  cmd->add_option("--estimates", args->estimates, "CSV file of estimates");
  add_trajectory_options(cmd, args->trajectory);
  cmd->add_option("--confidence", args->confidence, "confidence level of the test (default 0.99)")
      ->check(CLI::Range(0.5, 0.999999999));
  add_log_base_option(cmd, args->log_base, "of the estimates");
  add_json_flag(cmd, args->json, "print JSON");
  cmd->callback([args] { throw CLI::RuntimeError(run_crosscheck(*args)); });
}

}  // namespace apx::cli

// `apx crosscheck MODEL --trajectory FILE --curve CSV --horizon T`: every policy of a published
// run (e.g. every 20 iterations) against the estimate that run logged for it, with apx's own
// sampled estimate (many more trajectories) as the reference; a figure through gnuplot.
#include <cmath>
#include <cstdlib>
#include <cstdio>
#include <iomanip>
#include <iostream>
#include <map>
#include <optional>
#include <sstream>
#include <boost/math/special_functions/gamma.hpp>
#include <nlohmann/json.hpp>

#include "apx/engine/bounds.hpp"
#include "apx/common/error.hpp"
#include "apx/common/json_input.hpp"
#include "apx/sampling/sampler.hpp"
#include "apx/sampling/trajectory.hpp"
#include "cli.hpp"

namespace apx::cli {

void add_trajectory_options(CLI::App* cmd, TrajectoryArgs& a) {
  cmd->add_option("--trajectory", a.file,
                  "instead of POLICY: a run's policies, {\"memory\", \"parameterization\": \"logits\", \"iterations\": "
                  "[{\"iteration\", \"rows\"}]}");
  cmd->add_option("--curve", a.curve, "with --trajectory: the run's CSV iteration,<estimate>; the estimate at iteration "
                                      "i + 1 is taken to come from the policy of iteration i");
  cmd->add_option("--samples", a.samples, "with --trajectory: apx's trajectories per policy (default 20000)")
      ->check(CLI::Range(2, 100000000));
  add_seed_option(cmd, a.seed, "with --trajectory: seed of apx's samples (default 1)");
  add_threads_option(cmd, a.threads, "with --trajectory: worker threads (default 1)");
  cmd->add_option("--certify-every", a.certify_every,
                  "with --trajectory: also the certified H (bounds mode, interval) of every N-th policy, the first and the "
                  "last (default 0: none; about 90 s per policy on the grid world at T=10)")
      ->check(CLI::Range(0, 1000000));
  cmd->add_option("--certify-merge-bits", a.certify_merge_bits,
                  "with --certify-every: bounds mode's merge grid 2^-B (default 40; 12 takes a third of the time on the "
                  "grid world at T=10 with enclosures about 2e-5 wide, still certified)")
      ->check(CLI::Range(1, 52));
  cmd->add_option("--generator", a.generator,
                  "with --trajectory: draw apx's trajectories from this model (same observations, actions and number of "
                  "types), while the posteriors use MODEL, as an estimator that samples one process and filters with "
                  "another does (e.g. apx gridworld --uniform-start --robot-lag); not with --certify-every");
  cmd->add_option("--csv", a.csv, "with --trajectory: the table to write (default apx-crosscheck-run.csv)");
  cmd->add_option("--plot", a.plot, "with --trajectory: write PREFIX.png and PREFIX.svg with gnuplot");
  add_checkpoint_options(cmd, a.checkpoint, "policies (with --trajectory)");
}

namespace {
// One policy of the run, as apx measured it: the unit a checkpoint records.
struct PolicyRow {
  int iteration = 0;
  double entropy = 0, se = 0;               // apx's sampled estimate
  bool certified = false;
  double lower = 0, upper = 0;              // the certified enclosure, when certified
};

nlohmann::json row_json(const PolicyRow& r) {
  nlohmann::json j = {{"iteration", r.iteration}, {"entropy", checkpoint_double(r.entropy)}, {"se", checkpoint_double(r.se)}};
  if (r.certified) {
    j["lower"] = checkpoint_double(r.lower);
    j["upper"] = checkpoint_double(r.upper);
  }
  return j;
}

PolicyRow row_from_json(const nlohmann::json& j, const std::string& file) {
  if (!j.is_object() || !j.contains("iteration") || !j["iteration"].is_number_integer() || !j.contains("entropy") ||
      !j.contains("se"))
    throw InputError(file, "/state/rows", "holds a row that is not one of a policy", "start afresh without --resume");
  PolicyRow r;
  r.iteration = j["iteration"].get<int>();
  r.entropy = read_checkpoint_double(j["entropy"], file, "/state/rows");
  r.se = read_checkpoint_double(j["se"], file, "/state/rows");
  r.certified = j.contains("lower");
  if (r.certified) {
    r.lower = read_checkpoint_double(j["lower"], file, "/state/rows");
    r.upper = read_checkpoint_double(j.value("upper", nlohmann::json()), file, "/state/rows");
  }
  return r;
}
}  // namespace

namespace {
// Policy k of the run, measured: apx's sampled estimate, and the certified H when it is due.
PolicyRow measure_policy(const Model& m, const TrajectoryArgs& a, int horizon, bool log2, const std::vector<TrajectoryEntry>& policies,
                         std::size_t k, const std::optional<Model>& generator) {
  const Policy& p = policies[k].policy;
  PolicyRow row;
  row.iteration = policies[k].iteration;
  SamplerOptions so;
  so.horizon = horizon;
  so.samples = a.samples;
  so.seed = a.seed + static_cast<std::uint64_t>(row.iteration);
  so.threads = a.threads;
  so.gradient = false;
  so.log2 = log2;
  Sampler sampler(m, p);
  if (generator) sampler.set_generator(*generator);
  const SampledEstimate e = sampler.estimate(so);
  row.entropy = e.entropy;
  row.se = e.entropy_se;
  // the certified value, for every N-th policy and the last
  if (a.certify_every > 0 && (k % static_cast<std::size_t>(a.certify_every) == 0 || k + 1 == policies.size())) {
    BoundsOptions bo;
    bo.horizon = horizon;
    bo.log2 = log2;
    bo.max_beliefs = 5e7;
    bo.merge_bits = a.certify_merge_bits;
    const BoundsResult b = bounds_policy_entropy(m, p, bo);
    row.certified = true;
    row.lower = b.lower;
    row.upper = b.upper;
  }
  return row;
}

// The rows against the logged curve: the table's CSV and the statistics the summary prints.
struct CurveComparison {
  std::string csv;
  int certified = 0, cert_pub = 0;
  double cert_gap = 0, cert_dev = 0;  // sum of published - certified; largest |apx sampled - certified| / se
  double cert_width = 0;              // widest certified enclosure
  double zc = 0;
  int compared = 0, outside = 0;
  double zsum = 0, z2sum = 0, gap = 0;
  double z_first = std::nan("");  // z of the first compared policy (iteration 0 on a published run)
  int it_first = -1;
};

CurveComparison compare_with_curve(const std::vector<PolicyRow>& rows, const std::map<int, double>& curve, const TrajectoryArgs& a) {
  CurveComparison c;
  std::ostringstream csv;
  csv << "iteration,published,apx_sampled,apx_se,z,certified_lower,certified_upper,z_certified\n" << std::setprecision(10);
  c.zc = two_sided_normal_quantile(1 - a.confidence);
  for (const PolicyRow& row : rows) {
    const int it = row.iteration;
    auto pub = curve.find(it + 1);
    std::string cert_cols = ",,";
    double cert_mid = std::nan("");
    if (row.certified) {
      std::ostringstream cc;
      cc << std::setprecision(17) << "," << row.lower << "," << row.upper;
      cert_cols = cc.str();
      cert_mid = 0.5 * (row.lower + row.upper);
      c.cert_width = std::max(c.cert_width, row.upper - row.lower);
      c.cert_dev = std::max(c.cert_dev, std::abs(row.entropy - cert_mid) / row.se);
      ++c.certified;
    }
    csv << it << ",";
    if (pub == curve.end()) {
      csv << "," << row.entropy << "," << row.se << "," << cert_cols << ",\n";
      continue;
    }
    // the published estimate's own standard error, from apx's spread at the run's M = 2000
    const double se_pub = row.se * std::sqrt(static_cast<double>(a.samples) / 2000.0);
    const double z = (pub->second - row.entropy) / std::sqrt(se_pub * se_pub + row.se * row.se);
    csv << pub->second << "," << row.entropy << "," << row.se << "," << z << cert_cols << ",";
    if (!std::isnan(cert_mid)) {
      csv << (pub->second - cert_mid) / se_pub;
      c.cert_gap += pub->second - cert_mid;
      ++c.cert_pub;
    }
    csv << "\n";
    if (c.compared == 0) {
      c.z_first = z;
      c.it_first = it;
    }
    ++c.compared;
    c.zsum += z;
    c.z2sum += z * z;
    c.gap += pub->second - row.entropy;
    if (std::abs(z) > c.zc) ++c.outside;
  }
  c.csv = csv.str();
  return c;
}

// The summary; whether the logged estimates agree with the model.
bool print_curve_comparison(const CurveComparison& c, const TrajectoryArgs& a, bool generator) {
  const double expected = c.compared * (1 - a.confidence);
  const bool consistent = c.outside <= std::max(1.0, 3 * expected);
  std::ostringstream width;
  width << std::setprecision(2) << c.cert_width;
  std::cout << std::setprecision(4) << "policies compared " << c.compared << " (apx: " << a.samples
            << " sampled trajectories each, double; the run: M = 2000 assumed)\n"
            << (generator ? "trajectories drawn from " + a.generator + ", posteriors from the model\n" : "")
            << "mean of published - apx " << c.gap / c.compared << " (bits)\n"
            << "mean z " << c.zsum / c.compared << "; |z| > " << c.zc << " for " << c.outside << " of " << c.compared
            << " (about " << expected << " expected by chance)\n"
            << "z of the first policy (iteration " << c.it_first << ") " << c.z_first << "\n"
            << "sum of z^2 " << c.z2sum << " over " << c.compared << " policies (chi-square with " << c.compared
            << " degrees of freedom if the log estimates this model: P(larger) = "
            << boost::math::gamma_q(0.5 * c.compared, 0.5 * c.z2sum) << ")\n"
            << "lower tail of the same chi-square: P(smaller) = " << boost::math::gamma_p(0.5 * c.compared, 0.5 * c.z2sum)
            << " (small when the log scatters less than this model predicts)\n"
            << (c.certified > 0 ? "certified H for " + std::to_string(c.certified) +
                                      " policies (interval, bounds mode): apx's sampled estimates within " +
                                      std::to_string(c.cert_dev) + " standard errors of them; mean of published - certified " +
                                      std::to_string(c.cert_pub ? c.cert_gap / c.cert_pub : 0.0) + " bits; widest enclosure " +
                                      width.str() + "\n"
                                : "")
            << (consistent ? "CONSISTENT" : "INCONSISTENT") << ": the logged estimates "
            << (consistent ? "agree" : "do not agree") << " with the model as given\n"
            << "table " << a.csv << "\n";
  return consistent;
}

void plot_curve_comparison(const TrajectoryArgs& a, bool certified) {
  std::ostringstream g;
  g << "set datafile separator ','\nset key top right\nset grid\n"
    << "set xlabel 'iteration'\nset ylabel 'H(S0 | Y) estimate (bits)'\n"
    << "set title 'published run against apx (sampled, " << a.samples << " trajectories per policy)'\n"
    << "plot '" << a.csv << "' every ::1 using 1:2 with linespoints title 'published log (M = 2000)', \\\n"
    << "     '' every ::1 using 1:3:4 with yerrorlines title 'apx sampled, same policy'"
    << (certified ? ", \\\n     '' every ::1 using 1:6 with points pt 7 ps 1.2 title 'apx certified (exact enumeration)'" : "")
    << "\n";
  render_gnuplot(a.plot, g.str());
  std::cout << "figure " << a.plot << ".png, " << a.plot << ".svg\n";
}

// The rows a checkpoint recorded, checked against the trajectory's iterations.
std::vector<PolicyRow> restored_rows(const Checkpoint& checkpoint, const std::vector<TrajectoryEntry>& policies) {
  std::vector<PolicyRow> rows;
  const nlohmann::json& state = checkpoint.state();
  if (state.is_null()) return rows;
  if (!state.contains("rows") || !state["rows"].is_array() || state["rows"].size() > policies.size())
    throw InputError(checkpoint.file(), "/state/rows", "does not hold this run's policies", "start afresh without --resume");
  for (const auto& j : state["rows"]) {
    rows.push_back(row_from_json(j, checkpoint.file()));
    if (rows.back().iteration != policies[rows.size() - 1].iteration)
      throw InputError(checkpoint.file(), "/state/rows", "does not follow the trajectory's iterations", "start afresh without --resume");
  }
  return rows;
}
}  // namespace

int crosscheck_trajectory(const Model& m, const TrajectoryArgs& a, int horizon, bool log2) {
  if (a.curve.empty()) throw InputError("", "--curve", "--trajectory needs --curve", "give the run's logged estimates");
  // each file read once: parsed, and fingerprinted for the checkpoint
  const std::string trajectory_text = read_text_file(a.file, "JSON");
  const std::vector<TrajectoryEntry> policies = trajectory_from_json(parse_json_text(trajectory_text, a.file), a.file, m);
  const std::string curve_text = read_text_file(a.curve, "CSV");
  const auto curve = curve_from_text(curve_text, a.curve);
  std::optional<Model> generator;
  if (!a.generator.empty()) {
    if (a.certify_every > 0)
      throw InputError("", "--generator",
                       "with a generator the log estimates E_generator[H_model(S0 | y)], which --certify-every does not "
                       "compute (it certifies H under MODEL)",
                       "drop --certify-every, or drop --generator");
    generator = load_model(a.generator);
  }
  // The table is written whole at the end (through a temporary file and a rename), so an
  // error or Ctrl-C part way leaves no partial file; whether it can be written is checked now.
  check_writable(a.csv, "the table");
  // what the rows depend on (not --threads, --confidence or the outputs: the summary is made
  // from the rows at the end)
  std::string generator_print = "none";
  if (generator) generator_print = fingerprint(model_to_json(*generator).dump());
  Checkpoint checkpoint(a.checkpoint, "crosscheck",
                        {{"model", fingerprint(model_to_json(m).dump())},
                         {"trajectory", fingerprint(trajectory_text)},
                         {"curve", fingerprint(curve_text)},
                         {"generator", generator_print},
                         {"options", "horizon " + std::to_string(horizon) + ", samples " + std::to_string(a.samples) +
                                         ", seed " + std::to_string(a.seed) + ", certify every " +
                                         std::to_string(a.certify_every) + ", certify merge bits " +
                                         std::to_string(a.certify_merge_bits) + ", log base " + (log2 ? "2" : "e")}});
  std::vector<PolicyRow> rows = restored_rows(checkpoint, policies);
  auto state = [&] {
    nlohmann::json done = nlohmann::json::array();
    for (const PolicyRow& r : rows) done.push_back(row_json(r));
    return nlohmann::json{{"rows", done}};
  };
  try {
    for (std::size_t k = rows.size(); k < policies.size(); ++k) {
      rows.push_back(measure_policy(m, a, horizon, log2, policies, k, generator));
      checkpoint.save(state);
    }
  } catch (const Interrupted&) {
    checkpoint.save_interrupted(state, std::to_string(rows.size()) + " of " + std::to_string(policies.size()) + " policies");
    throw;
  }
  checkpoint.save(state, true);
  const CurveComparison c = compare_with_curve(rows, curve, a);
  if (c.compared == 0) throw InputError(a.curve, "", "no iteration of the trajectory has a logged estimate", "check the files");
  write_file_whole(a.csv, c.csv, "the table");
  const bool consistent = print_curve_comparison(c, a, generator.has_value());
  if (!a.plot.empty()) plot_curve_comparison(a, c.certified > 0);
  return consistent ? 0 : 1;
}

}  // namespace apx::cli

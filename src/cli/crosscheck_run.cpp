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

#include "apx/bounds.hpp"
#include "apx/error.hpp"
#include "apx/json_input.hpp"
#include "apx/sampler.hpp"
#include "apx/trajectory.hpp"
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
}

int crosscheck_trajectory(const Model& m, const TrajectoryArgs& a, int horizon, bool log2) {
  if (a.curve.empty()) throw InputError("", "--curve", "--trajectory needs --curve", "give the run's logged estimates");
  const std::vector<TrajectoryEntry> policies = trajectory_from_json(read_json_file(a.file), a.file, m);
  const auto curve = curve_from_text(read_text_file(a.curve, "CSV"), a.curve);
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
  std::ostringstream csv;
  csv << "iteration,published,apx_sampled,apx_se,z,certified_lower,certified_upper,z_certified\n" << std::setprecision(10);
  int certified = 0, cert_pub = 0;
  double cert_gap = 0, cert_dev = 0;  // sum of published - certified; largest |apx sampled - certified| / se
  double cert_width = 0;              // widest certified enclosure
  const double zc = two_sided_normal_quantile(1 - a.confidence);
  int compared = 0, outside = 0;
  double zsum = 0, z2sum = 0, gap = 0;
  double z_first = std::nan("");  // z of the first compared policy (iteration 0 on a published run)
  int it_first = -1;
  const std::size_t n_pol = policies.size();
  for (std::size_t k = 0; k < n_pol; ++k) {
    const Policy& p = policies[k].policy;
    const int it = policies[k].iteration;
    SamplerOptions so;
    so.horizon = horizon;
    so.samples = a.samples;
    so.seed = a.seed + static_cast<std::uint64_t>(it);
    so.threads = a.threads;
    so.gradient = false;
    so.log2 = log2;
    Sampler sampler(m, p);
    if (generator) sampler.set_generator(*generator);
    SampledEstimate e = sampler.estimate(so);
    auto pub = curve.find(it + 1);
    // the certified value, for every N-th policy and the last
    std::string cert_cols = ",,";
    double cert_mid = std::nan("");
    if (a.certify_every > 0 && (k % static_cast<std::size_t>(a.certify_every) == 0 || k + 1 == n_pol)) {
      BoundsOptions bo;
      bo.horizon = horizon;
      bo.log2 = log2;
      bo.max_beliefs = 5e7;
      bo.merge_bits = a.certify_merge_bits;
      BoundsResult b = bounds_policy_entropy(m, p, bo);
      std::ostringstream c;
      c << std::setprecision(17) << "," << b.lower << "," << b.upper;
      cert_cols = c.str();
      cert_mid = 0.5 * (b.lower + b.upper);
      cert_width = std::max(cert_width, b.upper - b.lower);
      cert_dev = std::max(cert_dev, std::abs(e.entropy - cert_mid) / e.entropy_se);
      ++certified;
    }
    csv << it << ",";
    if (pub == curve.end()) {
      csv << "," << e.entropy << "," << e.entropy_se << "," << cert_cols << ",\n";
      continue;
    }
    // the published estimate's own standard error, from apx's spread at the run's M = 2000
    const double se_pub = e.entropy_se * std::sqrt(static_cast<double>(a.samples) / 2000.0);
    const double z = (pub->second - e.entropy) / std::sqrt(se_pub * se_pub + e.entropy_se * e.entropy_se);
    csv << pub->second << "," << e.entropy << "," << e.entropy_se << "," << z << cert_cols << ",";
    if (!std::isnan(cert_mid)) {
      csv << (pub->second - cert_mid) / se_pub;
      cert_gap += pub->second - cert_mid;
      ++cert_pub;
    }
    csv << "\n";
    if (compared == 0) {
      z_first = z;
      it_first = it;
    }
    ++compared;
    zsum += z;
    z2sum += z * z;
    gap += pub->second - e.entropy;
    if (std::abs(z) > zc) ++outside;
  }
  if (compared == 0) throw InputError(a.curve, "", "no iteration of the trajectory has a logged estimate", "check the files");
  write_file_whole(a.csv, csv.str(), "the table");
  const double expected = compared * (1 - a.confidence);
  const bool consistent = outside <= std::max(1.0, 3 * expected);
  std::cout << std::setprecision(4) << "policies compared " << compared << " (apx: " << a.samples
            << " sampled trajectories each, double; the run: M = 2000 assumed)\n"
            << (generator ? "trajectories drawn from " + a.generator + ", posteriors from the model\n" : "")
            << "mean of published - apx " << gap / compared << " (bits)\n"
            << "mean z " << zsum / compared << "; |z| > " << zc << " for " << outside << " of " << compared
            << " (about " << expected << " expected by chance)\n"
            << "z of the first policy (iteration " << it_first << ") " << z_first << "\n"
            << "sum of z^2 " << z2sum << " over " << compared << " policies (chi-square with " << compared
            << " degrees of freedom if the log estimates this model: P(larger) = "
            << boost::math::gamma_q(0.5 * compared, 0.5 * z2sum) << ")\n"
            << "lower tail of the same chi-square: P(smaller) = " << boost::math::gamma_p(0.5 * compared, 0.5 * z2sum)
            << " (small when the log scatters less than this model predicts)\n"
            << (certified > 0 ? "certified H for " + std::to_string(certified) +
                                      " policies (interval, bounds mode): apx's sampled estimates within " +
                                      std::to_string(cert_dev) + " standard errors of them; mean of published - certified " +
                                      std::to_string(cert_pub ? cert_gap / cert_pub : 0.0) + " bits; widest enclosure " +
                                      [&] { std::ostringstream w; w << std::setprecision(2) << cert_width; return w.str(); }() + "\n"
                              : "")
            << (consistent ? "CONSISTENT" : "INCONSISTENT") << ": the logged estimates "
            << (consistent ? "agree" : "do not agree") << " with the model as given\n"
            << "table " << a.csv << "\n";
  if (!a.plot.empty()) {
    std::ostringstream g;
    g << "set datafile separator ','\nset key top right\nset grid\n"
      << "set xlabel 'iteration'\nset ylabel 'H(S0 | Y) estimate (bits)'\n"
      << "set title 'published run against apx (sampled, " << a.samples << " trajectories per policy)'\n"
      << "plot '" << a.csv << "' every ::1 using 1:2 with linespoints title 'published log (M = 2000)', \\\n"
      << "     '' every ::1 using 1:3:4 with yerrorlines title 'apx sampled, same policy'"
      << (certified > 0 ? ", \\\n     '' every ::1 using 1:6 with points pt 7 ps 1.2 title 'apx certified (exact enumeration)'" : "")
      << "\n";
    render_gnuplot(a.plot, g.str());
    std::cout << "figure " << a.plot << ".png, " << a.plot << ".svg\n";
  }
  return consistent ? 0 : 1;
}

}  // namespace apx::cli

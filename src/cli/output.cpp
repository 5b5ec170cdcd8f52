#include <sys/resource.h>
#include <unistd.h>

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <sstream>
#include <fstream>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <iomanip>
#include <iostream>
#include <map>
#include <mutex>

#include "apx/common/error.hpp"
#include "apx/common/bytes.hpp"
#include "apx/runtime/ranks.hpp"
#include "cli.hpp"

namespace apx::cli {

namespace {
std::mutex g_progress_mutex;
bool g_progress_drawn = false;
}  // namespace

ProgressFn progress_bar(const std::string& when) {
  bool on = when == "always" || (when == "auto" && isatty(STDERR_FILENO));
  if (!on) return {};
  auto start = std::make_shared<std::chrono::steady_clock::time_point>(std::chrono::steady_clock::now());
  return [start](double fraction, const std::string& stage) {
    std::lock_guard<std::mutex> lock(g_progress_mutex);
    double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - *start).count();
    if (elapsed < 1.0) return;
    fraction = std::clamp(fraction, 0.0, 1.0);
    int width = 30, filled = static_cast<int>(fraction * width);
    double eta = fraction > 0 ? elapsed * (1 - fraction) / fraction : 0;
    std::fprintf(stderr, "\r[%s%s] %5.1f%%  %-12s elapsed %.0fs  ETA %.0fs ", std::string(filled, '#').c_str(),
                 std::string(width - filled, ' ').c_str(), 100 * fraction, stage.c_str(), elapsed, eta);
    std::fflush(stderr);
    g_progress_drawn = true;
  };
}

void render_gnuplot(const std::string& prefix, const std::string& commands) {
  // The names go into a gnuplot script and a shell command between single quotes.
  if (prefix.find('\'') != std::string::npos)
    throw InputError(prefix, "", "a --plot prefix cannot contain a single quote", "rename it");
  // gnuplot writes temporaries, renamed into place once both figures are complete
  const std::string png = temporary_name(prefix + ".png"), svg = temporary_name(prefix + ".svg");
  const std::string gp = temporary_name(prefix) + ".gp";
  write_file_whole(gp, "set terminal pngcairo size 900,540\nset output '" + png + "'\n" + commands +
                           "set terminal svg size 900,540\nset output '" + svg + "'\nreplot\nunset output\n",
                   "the gnuplot script");
  const int rc = std::system(("gnuplot '" + gp + "' 2>/dev/null").c_str());
  std::remove(gp.c_str());
  if (rc != 0) {
    std::remove(png.c_str());
    std::remove(svg.c_str());
    throw InputError(prefix, "", "gnuplot failed", "install gnuplot (Debian: gnuplot-nox) or drop --plot");
  }
  publish_file(png, prefix + ".png", "the figure");
  publish_file(svg, prefix + ".svg", "the figure");
}

std::string with_flags(const std::string& raw) {
  return render_options(raw, [](const std::string& name, const std::string& value) {
    std::string flag = "--" + name;
    std::replace(flag.begin(), flag.end(), '_', '-');
    return value.empty() ? flag : flag + " " + value;
  });
}

void finish_progress() {
  std::lock_guard<std::mutex> lock(g_progress_mutex);
  if (g_progress_drawn) std::fprintf(stderr, "\n");
  g_progress_drawn = false;
}

void add_model_argument(CLI::App* cmd, std::string& model) {
  cmd->add_option("model", model, "model file (apx-model/1)")->required();
}

CLI::Option* add_policy_argument(CLI::App* cmd, std::string& policy, const std::string& what) {
  return cmd->add_option("policy", policy, "policy file (apx-policy/1)" + (what.empty() ? "" : "; " + what));
}

CLI::Option* add_horizon_option(CLI::App* cmd, std::string& horizon) {
  return cmd->add_option("--horizon,-T", horizon, "horizon T >= 0: observations o_0..o_T")->required();
}

void add_log_base_option(CLI::App* cmd, std::string& log_base, const std::string& what) {
  CLI::Option* o = add_table_option(cmd, cmd->get_name(), "log_base", log_base);
  if (!what.empty()) o->description(o->get_description() + " " + what);
}

void add_threads_option(CLI::App* cmd, int& threads, const std::string& help, int min_threads) {
  cmd->add_option("--threads", threads, help)->check(CLI::Range(min_threads, 4096));
}

void add_json_flag(CLI::App* cmd, bool& json, const std::string& help) { cmd->add_flag("--json", json, help); }

void add_progress_option(CLI::App* cmd, std::string& progress) {
  cmd->add_option("--progress", progress, "progress bar on stderr: auto (when stderr is a terminal), always, never")
      ->check(CLI::IsMember({"auto", "always", "never"}));
}

void add_max_seconds_option(CLI::App* cmd, double& max_seconds) { add_table_option(cmd, cmd->get_name(), "max_seconds", max_seconds); }

int parse_horizon(const std::string& text, bool infinite) {
  if (infinite && (text == "inf" || text == "infinity")) return kInfiniteHorizon;
  bool digits = !text.empty() && text.size() <= 9 && std::all_of(text.begin(), text.end(), [](char c) { return c >= '0' && c <= '9'; });
  if (!digits)
    throw InputError("", "--horizon", "\"" + excerpt(text) + "\" is not a horizon",
                     infinite ? "pass an integer T >= 0, such as --horizon 3, or inf" : "pass an integer T >= 0, such as --horizon 3");
  return std::stoi(text);
}

CLI::Validator finite_number(bool zero_means_none) {
  return CLI::Validator(
      [zero_means_none](std::string& v) -> std::string {
        try {
          std::size_t used = 0;
          const double x = std::stod(v, &used);
          if (used == v.size() && std::isfinite(x) && (x > 0 || (zero_means_none && x == 0))) return "";
        } catch (...) {
        }
        return (zero_means_none ? "must be a finite number >= 0 (0: no limit), found \"" : "must be a finite number > 0, found \"") +
               excerpt(v) + "\"";
      },
      zero_means_none ? "SECONDS" : "POSITIVE");
}

CLI::Validator positive_finite() { return finite_number(false); }

EngineOptions certified_options(const Policy& p, const std::string& horizon, const std::string& log_base) {
  EngineOptions o;
  o.horizon = parse_horizon(horizon);
  o.arithmetic = p.has_rational_probabilities() ? Arithmetic::Exact : Arithmetic::Interval;
  o.precision_bits = 128;
  o.log2 = log_base == "2";
  o.threads = 2;
  return o;
}

std::string describe_arithmetic(const EngineResult& r) {
  if (r.arithmetic == "exact")
    return "exact (rational probabilities and derivatives; logarithms enclosed by MPFI at " +
           std::to_string(r.precision_bits) + " bits): certified";
  if (r.arithmetic == "interval" && r.mode == "bounds")
    return "interval (two passes in doubles, rounded down and up, own logarithm bounds): certified";
  if (r.arithmetic == "interval")
    return r.precision_bits <= 53 ? "interval (double intervals, outward rounding): certified"
                                  : "interval (MPFI at " + std::to_string(r.precision_bits) + " bits): certified";
  return "double (plain floating point): NOT certified";
}

std::string horizon_text(int horizon) { return horizon == kInfiniteHorizon ? "inf" : std::to_string(horizon); }
nlohmann::json horizon_json(int horizon) { return horizon == kInfiniteHorizon ? nlohmann::json("inf") : nlohmann::json(horizon); }

void note_file_horizon(const Model& m, int horizon) {
  if (m.file_first_observe_step >= 0) std::cerr << "note: imported model: " << file_horizon_text(m, horizon) << "\n";
}

nlohmann::json horizon_bounds_json(const EngineResult& r) {
  const FrontierReport& f = r.frontier;
  nlohmann::json levels = nlohmann::json::array();
  for (std::size_t t = 0; t < f.level_lower.size(); ++t) levels.push_back({{"depth", t}, {"lower", f.level_lower[t]}, {"upper", f.level_upper[t]}});
  return {{"exact", false},
          {"method", "levels 0..depth of bounds mode, each bounding H at every horizon >= its depth between H(S0 | Y_{0:t}, "
                     "class of S_{t+1}) and H(S0 | Y_{0:t}) (docs/horizon.md)"},
          {"gap", r.entropy.width()},
          {"depth", f.depth},
          {"reached_horizon", f.reached},
          {"cut_mass", f.cut_mass},
          {"unexpanded_nodes", f.unexpanded},
          {"future_classes", f.classes},
          {"stopped_by", f.stopped},
          {"levels", levels}};
}

nlohmann::json result_json(const EngineResult& r, const Model& m, const Policy& p) {
  nlohmann::json j;
  j["arithmetic"] = r.arithmetic;
  j["log_base"] = r.log_base;
  j["horizon"] = horizon_json(r.horizon);
  if (m.file_first_observe_step >= 0) j["file_horizon"] = file_horizon_json(m, r.horizon);  // an imported model
  if (r.frontier.used) j["horizon_bounds"] = horizon_bounds_json(r);
  if (!r.gradient.empty()) j["derivatives"] = r.derivatives;  // how the gradient was computed
  // A count beyond 64 bits stays exact as a decimal string.
  j["sequences"] = r.sequences.empty()         ? nlohmann::json(nullptr)  // not counted (bounds mode, too many to count)
                   : r.sequences.size() <= 19 ? nlohmann::json(std::stoull(r.sequences))
                                              : nlohmann::json(r.sequences);
  j["entropy"] = {{"lower", r.entropy.lower}, {"upper", r.entropy.upper}};
  auto key = [&](int idx) {
    int q = idx / m.n_actions(), a = idx % m.n_actions();
    nlohmann::json h = nlohmann::json::array();
    for (int o : p.histories[q]) h.push_back(m.observations[o]);
    return std::make_pair(h, m.actions[a]);
  };
  j["gradient"] = nlohmann::json::array();
  for (std::size_t i = 0; i < r.gradient.size(); ++i) {
    auto [h, a] = key(static_cast<int>(i));
    j["gradient"].push_back({{"history", h}, {"action", a}, {"lower", r.gradient[i].lower}, {"upper", r.gradient[i].upper}});
  }
  if (!r.hessian.empty()) {
    j["hessian"] = nlohmann::json::array();
    std::size_t D = r.gradient.size();
    for (std::size_t i = 0; i < D; ++i)
      for (std::size_t k = 0; k < D; ++k) {
        const Enclosure& e = r.hessian[i * D + k];
        if (e.lower == "0" && e.upper == "0") continue;  // exactly zero: left out
        auto [h1, a1] = key(static_cast<int>(i));
        auto [h2, a2] = key(static_cast<int>(k));
        j["hessian"].push_back({{"row", {{"history", h1}, {"action", a1}}},
                                {"col", {{"history", h2}, {"action", a2}}},
                                {"lower", e.lower},
                                {"upper", e.upper}});
      }
  }
  j["certified"] = r.arithmetic != "double";
  j["precision_bits"] = r.precision_bits;
  j["classes"] = r.classes;
  j["hull_merges"] = r.hull_merges;
  j["pruned_mass"] = r.pruned_mass;
  j["seconds"] = r.seconds;
  return j;
}

void print_horizon_bounds(std::ostream& os, const EngineResult& r) {
  const FrontierReport& f = r.frontier;
  static const std::map<std::string, std::string> why = {
      {"horizon", "the horizon"},
      {"gap", "the gap target (--gap)"},
      {"budget", "the next level's beliefs over the budget (--max-work)"},
      {"stalled", "the gap no longer narrowing"},
      {"time", "the time limit (--max-seconds)"},
      {"expanded", "nothing left to expand"}};
  const auto it = why.find(f.stopped);
  os << "bounds     NOT EXACT: H bounded from levels 0.." << f.depth << " (each level bounds H at every horizon past it, "
     << "docs/horizon.md); stopped by " << (it == why.end() ? f.stopped : it->second) << "\n"
     << "           gap " << std::setprecision(3) << r.entropy.width() << (r.log_base == "2" ? " bits" : " nats")
     << "; histories of probability " << f.cut_mass << " left unexpanded before the last level (" << f.unexpanded
     << " beliefs); the lower bound's genie reveals the class of the next state (" << f.classes << " classes)\n";
}

void print_summary(std::ostream& os, const EngineResult& r, const Model& m, const Policy& p, const std::string& mode,
                   int threads, const std::string& note) {
  os << "model      " << (m.name.empty() ? m.file : m.name + " (" + m.file + ")") << ": " << m.n_states() << " states, "
     << m.n_obs() << " observations, " << m.n_actions() << " actions, |S0| = " << m.initial_support.size()
     << (m.action_dependent() ? "; transitions depend on the action (a general POMDP)" : "") << "\n";
  os << "policy     " << p.file << ": memory K=" << p.memory << ", " << p.n_memory() << " memory states, "
     << (p.param == Parameterization::Logits ? "logits" : "probabilities") << "\n";
  os << "horizon    T=" << horizon_text(r.horizon)
     << (r.horizon == kInfiniteHorizon ? " (observations o_0, o_1, ...)" : " (observations o_0..o_" + std::to_string(r.horizon) + ")")
     << "\n";
  if (m.file_first_observe_step >= 0) os << "imported   " << file_horizon_text(m, r.horizon) << "\n";
  os << "arithmetic " << describe_arithmetic(r) << "\n";
  os << "run        " << mode << " mode, " << threads << " thread(s), " << (r.sequences.empty() ? "uncounted" : r.sequences)
     << " sequences with P(y) > 0, " << r.classes << " "
     << (mode == "tree"              ? "nodes"
         : r.frontier.used          ? "merged beliefs (levels 0.." + std::to_string(r.frontier.depth) + ")"
         : mode == "bounds"         ? "merged beliefs (steps 0..T-1)"
                                    : "classes") << ", " << std::fixed
     << std::setprecision(3)
     << r.seconds << " s\n";
  os.unsetf(std::ios::floatfield);
  if (r.hull_merges > 0)
    os << "merging    " << r.hull_merges << " merges by fingerprint, each class holding the hull of its vectors (certified)\n";
  if (r.pruned_mass > 0)
    os << "pruning    histories of total probability <= " << std::setprecision(3) << r.pruned_mass
       << " left out; the enclosures include their largest possible contribution\n";
  os << note << "\n";
  std::string unit = r.log_base == "2" ? "bits" : "nats";
  if (r.frontier.used) print_horizon_bounds(os, r);
  os << "H(S0 | Y_{0:" << horizon_text(r.horizon) << "}) in " << unit << (r.frontier.used ? " (bounds, not exact)" : "")
     << "\n  lower " << r.entropy.lower << "\n  upper " << r.entropy.upper << "\n  width " << std::setprecision(3)
     << r.entropy.width() << "\n";
  if (!r.gradient.empty()) {
    os << "\ngradient dH/dtheta[q,a] (" << (r.arithmetic == "double" ? "uncertified" : "certified enclosures") << ", " << unit
       << "; " << (r.derivatives == "jets" ? "by jets" : "by the score identity") << ")\n";
    std::size_t col = 8;
    for (const auto& e : r.gradient) col = std::max(col, e.lower.size() + 2);
    const int w = static_cast<int>(col);
    os << "  " << std::left << std::setw(16) << "history q" << std::setw(14) << "action a" << std::setw(w) << "lower"
       << "upper\n";
    for (std::size_t i = 0; i < r.gradient.size(); ++i) {
      int q = static_cast<int>(i) / m.n_actions(), a = static_cast<int>(i) % m.n_actions();
      os << "  " << std::setw(16) << p.history_label(q, m) << std::setw(14) << m.actions[a] << std::setw(w)
         << r.gradient[i].lower << r.gradient[i].upper << "\n";
    }
  }
  if (!r.hessian.empty()) {
    std::size_t D = r.gradient.size(), nz = 0;
    double worst = 0;
    for (const auto& e : r.hessian) {
      if (!(e.lower == "0" && e.upper == "0")) ++nz;
      worst = std::max(worst, e.width());
    }
    os << "\nHessian: " << D << " x " << D << ", " << nz << " entries not exactly zero, widest enclosure "
       << std::setprecision(3) << worst << " (all entries with --json)\n";
    // Curvature at a glance: eigenvalues of the midpoint matrix, in doubles (uncertified).
    Eigen::MatrixXd mid(D, D);
    for (std::size_t i = 0; i < D; ++i)
      for (std::size_t k = 0; k < D; ++k) mid(i, k) = 0.5 * (r.hessian[i * D + k].lo + r.hessian[i * D + k].hi);
    Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(mid, Eigen::EigenvaluesOnly);
    if (eig.info() == Eigen::Success && D > 0)
      os << "  eigenvalues of the midpoint Hessian (double, uncertified): min " << std::setprecision(6)
         << eig.eigenvalues().minCoeff() << ", max " << eig.eigenvalues().maxCoeff() << "\n";
  }
}

nlohmann::json ranks_report(const std::vector<std::uint64_t>& exchanged_per_step, double seconds) {
  if (ranks::size() == 1) return nullptr;
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  const std::uint64_t peak = static_cast<std::uint64_t>(usage.ru_maxrss) * 1024;  // Linux: KiB
  ByteWriter mine;
  mine.field(peak), mine.field(seconds);
  const std::vector<ranks::Bytes> all = ranks::gather(0, mine.bytes());
  if (ranks::rank() != 0) return nullptr;
  nlohmann::json peaks = nlohmann::json::array(), times = nlohmann::json::array();
  for (const ranks::Bytes& b : all) {
    ByteReader in(b, "the ranks' report");
    peaks.push_back(in.take<std::uint64_t>());
    times.push_back(in.take<double>());
  }
  return {{"count", ranks::size()},
          {"peak_memory_bytes", peaks},
          {"seconds", times},
          {"exchanged_bytes_per_step", exchanged_per_step}};
}

std::string ranks_line(const nlohmann::json& report) {
  if (report.is_null()) return "";
  std::uint64_t total = 0, largest = 0, exchanged = 0;
  std::size_t slowest = 0;
  const auto& peaks = report["peak_memory_bytes"];
  const auto& times = report["seconds"];
  for (std::size_t r = 0; r < peaks.size(); ++r) {
    total += peaks[r].get<std::uint64_t>();
    largest = std::max(largest, peaks[r].get<std::uint64_t>());
    if (times[r].get<double>() > times[slowest].get<double>()) slowest = r;
  }
  for (const auto& b : report["exchanged_bytes_per_step"]) exchanged += b.get<std::uint64_t>();
  std::ostringstream line;
  line << "ranks      " << report["count"].get<int>() << " MPI ranks: peak memory " << std::fixed << std::setprecision(1)
       << total / 1048576.0 << " MiB in all, " << largest / 1048576.0 << " MiB at most on one; slowest rank " << slowest
       << " (" << std::setprecision(2) << times[slowest].get<double>() << " s); " << std::setprecision(1)
       << exchanged / 1048576.0 << " MiB exchanged\n";
  return line.str();
}

}  // namespace apx::cli

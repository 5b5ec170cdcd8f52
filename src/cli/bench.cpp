// `apx bench`: sequences per second and classes per second in each arithmetic, on fixed models.
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <sstream>
#include <thread>

#include <algorithm>
#include <cstdlib>  // std::system; mkdtemp (POSIX) comes with it on glibc

#include "apx/numbers/thread_caches.hpp"
#include "apx/common/error.hpp"
#include "apx/sampling/training.hpp"
#include "apx/claims/random_model.hpp"
#include "cli.hpp"

namespace apx::cli {

namespace {

// A Python 3 that has mpmath (Debian's python3-mpmath), or "" when none does.
std::string python_with_mpmath() {
  for (const char* py : {"/usr/bin/python3", "python3"}) {
    const std::string probe = std::string(py) + " -c 'import mpmath' >/dev/null 2>&1";
    if (std::system(probe.c_str()) == 0) return py;
  }
  return "";
}

// The peer's value lies in apx's certified enclosure, up to its own 40-digit rounding.
bool within(const Enclosure& e, const std::string& value) {
  auto v = parse_rational(value);
  auto lo = parse_rational(e.lower), hi = parse_rational(e.upper);
  if (!v || !lo || !hi) return false;
  static const Rational relative = *parse_rational("1e-30"), absolute = *parse_rational("1e-35");
  const Rational slack = abs(*v) * relative + absolute;
  return *lo - slack <= *v && *v <= *hi + slack;
}

struct PeerRun {
  bool agrees = false;
  double seconds = 0;
  std::string problem;
};

// Runs tools/peer_mpmath.py on the case and checks its H, gradient and Hessian against apx's.
PeerRun run_peer(const std::string& python, const std::string& script, const std::string& model_file,
                 const std::string& policy_file, int horizon, int digits, const EngineResult& r, const Model& m,
                 const Policy& p) {
  PeerRun out;
  const std::string result_file = model_file + ".peer.json";
  const std::string cmd = python + " '" + script + "' '" + model_file + "' '" + policy_file + "' --horizon " +
                          std::to_string(horizon) + " --digits " + std::to_string(digits) + " > '" + result_file + "'";
  if (std::system(cmd.c_str()) != 0) {
    out.problem = "the peer failed: " + cmd;
    return out;
  }
  std::ifstream in(result_file);
  nlohmann::json j;
  try {
    in >> j;
  } catch (const std::exception& e) {
    out.problem = std::string("the peer's output is not JSON: ") + e.what();
    return out;
  }
  out.seconds = j.at("seconds").get<double>();
  auto index = [&](const nlohmann::json& key) {
    std::vector<int> h;
    for (const auto& o : key.at("history")) h.push_back(m.index_of_observation(o.get<std::string>()));
    const auto it = std::find(p.histories.begin(), p.histories.end(), h);
    if (it == p.histories.end()) return -1;
    const int a = m.index_of_action(key.at("action").get<std::string>());
    return a < 0 ? -1 : p.param_index(static_cast<int>(it - p.histories.begin()), a);
  };
  const std::size_t D = r.gradient.size();
  int bad = 0;
  if (j.at("sequences").get<std::int64_t>() != std::stoll(r.sequences)) out.problem = "sequence counts differ";
  if (!within(r.entropy, j.at("entropy").get<std::string>())) ++bad;
  for (const auto& g : j.at("gradient")) {
    const int i = index(g);
    if (i < 0 || !within(r.gradient[i], g.at("value").get<std::string>())) ++bad;
  }
  for (const auto& h : j.at("hessian")) {
    const int i = index(h.at("row")), k = index(h.at("col"));
    if (i < 0 || k < 0 || !within(r.hessian[i * D + k], h.at("value").get<std::string>())) ++bad;
  }
  if (bad > 0) out.problem = std::to_string(bad) + " of the peer's values lie outside apx's enclosures";
  out.agrees = out.problem.empty();
  return out;
}

// fn() on a new thread: each timed run starts with empty per-thread caches (the logarithms'
// memo), as a separate command would, instead of reusing the previous run's.
template <class Fn>
auto on_fresh_thread(Fn fn) {
  decltype(fn()) out;
  std::exception_ptr error;
  std::thread t([&] {
    const MpfrThreadCaches caches;  // freed as the thread ends (MPFR's own are per thread)
    try {
      out = fn();
    } catch (...) {
      error = std::current_exception();
    }
  });
  t.join();
  if (error) std::rethrow_exception(error);
  return out;
}

// `apx bench --derivatives`: the everyday case (a small hidden model, a K=2 logits
// policy, the Hessian) as a series in T, against the jets and the mpmath brute-force peer.
// --dump's folder, created if missing.
void make_dump_folder(const std::string& dump) {
  std::error_code ec;
  std::filesystem::create_directories(dump, ec);
  if (ec || !std::filesystem::is_directory(dump))
    throw InputError(dump, "", "cannot create the folder for --dump", "check the path and permissions");
}

// A case's model and policy as JSON files.
void write_case(const std::string& model_file, const std::string& policy_file, const Model& m, const Policy& p) {
  for (const auto& [file, text] : {std::pair{model_file, model_to_json(m).dump(1)}, std::pair{policy_file, policy_to_json(p, m).dump(1)}}) {
    write_file_whole(file, text + "\n", "the case");
  }
}

// The folder the peer reads the case from: --dump's (kept), or a temporary one removed on the
// way out, a throw included.
class CaseFolder {
 public:
  explicit CaseFolder(const std::string& dump) : keep_(!dump.empty()) {
    if (keep_) {
      make_dump_folder(dump);
      path_ = dump;
      return;
    }
    char dir_template[] = "/tmp/apx-bench-XXXXXX";
    const char* dir = mkdtemp(dir_template);
    if (!dir) throw InputError("/tmp", "", "cannot create a temporary folder for the peer", "check /tmp");
    path_ = dir;
  }
  ~CaseFolder() {
    std::error_code ec;
    if (!keep_) std::filesystem::remove_all(path_, ec);
  }
  CaseFolder(const CaseFolder&) = delete;
  CaseFolder& operator=(const CaseFolder&) = delete;
  const std::string& path() const { return path_; }

 private:
  bool keep_;
  std::string path_;
};

void bench_derivatives(int threads, int horizon_max, int jets_max, int peer_max, int digits, const std::string& peer,
                       const std::string& dump, const Model& m, const Policy& p) {
  const CaseFolder folder(dump);
  const std::string model_file = folder.path() + "/derivatives-model.json",
                    policy_file = folder.path() + "/derivatives-policy.json";
  write_case(model_file, policy_file, m, p);
  const std::string python = peer.empty() ? "" : python_with_mpmath();
  const bool have_peer = !python.empty() && std::filesystem::exists(peer);
  std::cout << "apx bench --derivatives: " << threads << " thread(s); seconds are timings on this machine\n"
            << "case: apx bench's first model (" << m.n_states() << " states, " << m.n_actions() << " actions, " << m.n_obs()
            << " observations), a K=2 logits policy (" << p.n_params() << " parameters), tree mode\n"
            << "Hessian certified to width 1e-25 (auto arithmetic: a first pass in double intervals, then MPFI at the bits "
               "shown; both passes timed); jets: the same bits with --derivatives jets; gradient alone: MPFI at those bits, "
               "and double intervals\n";
  if (have_peer)
    std::cout << "peer: " << peer << " (mpmath " << digits << " digits, " << python
              << "; uncertified), its values checked against apx's enclosures\n";
  else
    std::cout << "peer: skipped (" << (peer.empty() ? "--peer \"\"" : !std::filesystem::exists(peer) ? peer + " not found" : "no python3 with mpmath: apt-get install python3-mpmath") << ")\n";
  std::cout << std::right << std::setw(3) << "T" << std::setw(11) << "sequences" << std::setw(6) << "bits" << std::setw(10)
            << "H width" << std::setw(12) << "Hessian s" << std::setw(9) << "us/seq" << std::setw(10) << "jets s"
            << std::setw(12) << "grad MPFI" << std::setw(12) << "grad d-iv" << std::setw(10) << "peer s" << std::setw(10)
            << "peer/apx" << "  peer check\n";
  bool all_agree = true;
  for (int T = 2; T <= horizon_max; ++T) {
    EngineOptions o;
    o.horizon = T;
    o.arithmetic = Arithmetic::Interval;
    o.mode = Mode::Tree;
    o.threads = threads;
    o.hessian = true;
    PrecisionChoice choice;
    const EngineResult r = on_fresh_thread([&] { return evaluate_to_width(m, p, o, 1e-25, 0, choice); });
    const double apx_seconds = choice.first_seconds + r.seconds;
    std::cout << std::setw(3) << T << std::setw(11) << r.sequences << std::setw(6) << r.precision_bits << std::setw(10)
              << std::setprecision(2) << r.entropy.width() << std::fixed << std::setprecision(3) << std::setw(12)
              << apx_seconds << std::setprecision(1) << std::setw(9) << 1e6 * apx_seconds / std::stod(r.sequences)
              << std::setprecision(3);
    std::cout.flush();
    if (T <= jets_max) {
      EngineOptions j = o;
      j.derivatives = Derivatives::Jets;
      std::cout << std::setw(10) << on_fresh_thread([&] { return evaluate(m, p, j); }).seconds;
    } else {
      std::cout << std::setw(10) << "-";
    }
    EngineOptions g = o;
    g.hessian = false;
    std::cout << std::setw(12) << on_fresh_thread([&] { return evaluate(m, p, g); }).seconds;
    g.precision_bits = 53;
    std::cout << std::setw(12) << on_fresh_thread([&] { return evaluate(m, p, g); }).seconds;
    std::cout.flush();
    if (have_peer && T <= peer_max) {
      const PeerRun pr = run_peer(python, peer, model_file, policy_file, T, digits, r, m, p);
      all_agree = all_agree && pr.agrees;
      std::cout << std::setw(10) << std::setprecision(2) << pr.seconds << std::setw(9) << std::setprecision(0)
                << pr.seconds / apx_seconds << "x  " << (pr.agrees ? "agrees" : "DISAGREES: " + pr.problem);
    }
    std::cout.unsetf(std::ios::floatfield);
    std::cout << "\n";
  }
  if (!all_agree) throw CLI::RuntimeError(1);
}

}  // namespace

namespace {
struct BenchArgs {
  int threads = 1;
  bool quick = false;
  int only_case = -1;
  std::string dump;
  std::string only_arith;
  std::string train;
  int train_iterations = 2000;
  bool derivatives = false;
  int horizon_max = 6, jets_max = 5, peer_max = 4, peer_digits = 40;
  std::string peer = "tools/peer_mpmath.py";
};

// The first two cases' model (random_model seed 7), --derivatives' too.
const RandomModelSpec kSmallHidden{3, 2, 3, 0.2, 12};

// --train: the paper's sampled policy gradient, timed per iteration.
void bench_train(const BenchArgs& a) {
  Model m = load_model(a.train);
  Policy structure = zero_logits_policy(m, 2);
  TrainOptions o;
  o.horizon = 10;
  o.samples = 2000;
  o.iterations = a.train_iterations;
  o.threads = a.threads;
  std::vector<double> theta = initial_logits_uniform01(structure.n_params(), 1);
  auto log = train_policy(m, structure, theta, o, {});
  std::vector<double> first, last, all;
  double total = 0;
  for (const auto& r : log) {
    total += r.seconds;
    all.push_back(r.seconds);
    if (r.iteration <= 100) first.push_back(r.seconds);
    if (r.iteration > o.iterations - 100) last.push_back(r.seconds);
  }
  auto median = [](std::vector<double> v) {
    std::sort(v.begin(), v.end());
    return v.empty() ? 0.0 : 1000 * v[v.size() / 2];
  };
  std::cout << std::fixed << std::setprecision(3) << "sampled policy gradient on " << a.train
            << " (K=2, T=10, M=2000, " << a.threads << " thread(s))\n"
            << "  median ms per iteration: " << median(all) << " overall, " << median(first)
            << " in the first 100, " << median(last) << " in the last 100\n"
            << "  " << o.iterations << " iterations: " << total << " s; final estimate of H "
            << log.back().entropy << " bits (sampled, double)\n";
}

// The engine's speed on the fixed seeded cases, every arithmetic and mode.
void bench_cases(const BenchArgs& a) {
  const RandomModelSpec small_hidden = kSmallHidden;
  struct Case {
    const char* name;
    RandomModelSpec spec;
    int memory, horizon;
    bool logits, hessian;
  };
  std::vector<Case> cases = {
      {"3 states, 3 actions, 2 obs, K=2, T=3, Hessian", small_hidden, 2, 3, false, true},
      {"3 states, 3 actions, 2 obs, K=2, T=6, gradient", small_hidden, 2, a.quick ? 4 : 6, false, false},
      {"4 states, 2 actions, 3 obs, K=1, T=6, H only", {4, 3, 2, 0.3, 12}, 1, a.quick ? 4 : 6, false, false},
  };
  if (!a.dump.empty()) make_dump_folder(a.dump);  // as verify --write-counterexamples does
  std::cout << "apx bench: " << a.threads << " thread(s); seconds and rates are timings on this machine\n";
  std::cout << std::left << std::setw(48) << "case" << std::setw(10) << "arith" << std::setw(8) << "mode"
            << std::right << std::setw(12) << "sequences" << std::setw(10) << "classes" << std::setw(11) << "seconds"
            << std::setw(14) << "seq/s" << std::setw(14) << "classes/s" << "\n";
  for (std::size_t ci = 0; ci < cases.size(); ++ci) {
    const Case& c = cases[ci];
    if (a.only_case >= 0 && static_cast<std::size_t>(a.only_case) != ci) continue;
    Model m = random_model(7, c.spec);
    Policy p = random_policy(11, m, c.memory, c.logits);
    p.file = "(bench)";
    if (!a.dump.empty()) {
      std::string stem = a.dump + "/bench-case" + std::to_string(ci);
      write_case(stem + "-model.json", stem + "-policy.json", m, p);
    }
    for (Arithmetic ar : {Arithmetic::Exact, Arithmetic::Interval, Arithmetic::Double})
      for (Mode mode : {Mode::Tree, Mode::Merged}) {
        if (!a.only_arith.empty() && a.only_arith != arithmetic_name(ar)) continue;
        EngineOptions o;
        o.horizon = c.horizon;
        o.arithmetic = ar;
        o.mode = mode;
        o.threads = a.threads;
        o.precision_bits = ar == Arithmetic::Interval ? 53 : 128;
        o.gradient = c.name[std::string(c.name).size() - 1] != 'y';
        o.hessian = c.hessian;
        EngineResult r = evaluate(m, p, o);
        double seq = std::stod(r.sequences);
        std::cout << std::left << std::setw(48) << c.name << std::setw(10) << arithmetic_name(ar) << std::setw(8)
                  << (mode == Mode::Tree ? "tree" : "merged") << std::right << std::setw(12) << r.sequences
                  << std::setw(10) << r.classes << std::setw(11) << std::fixed << std::setprecision(4) << r.seconds
                  << std::setw(14) << std::setprecision(0) << seq / r.seconds << std::setw(14)
                  << r.classes / r.seconds << "\n";
        std::cout.unsetf(std::ios::floatfield);
      }
  }
}

void run_bench(const BenchArgs& a) {
  if (a.derivatives) {
    const Model m = random_model(7, kSmallHidden);
    Policy p = random_policy(11, m, 2, true);
    p.file = "(bench)";
    return bench_derivatives(a.threads, a.horizon_max, a.jets_max, a.peer_max, a.peer_digits, a.peer, a.dump, m, p);
  }
  if (!a.train.empty()) return bench_train(a);
  bench_cases(a);
}
}  // namespace

void add_bench(CLI::App& app) {
  auto args = std::make_shared<BenchArgs>();
  auto* cmd = app.add_subcommand("bench", "benchmark the engine on fixed seeded models (figures for the README)");
  add_threads_option(cmd, args->threads, "worker threads (default 1)");
  cmd->add_flag("--quick", args->quick, "smaller cases");
  cmd->add_option("--case", args->only_case, "run only this case (0, 1, 2)");
  cmd->add_option("--dump", args->dump, "write each case's model and policy as JSON into this folder, then run (--derivatives: its case, as derivatives-model.json and derivatives-policy.json)");
  cmd->add_option("--arithmetic", args->only_arith, "run only this arithmetic")->check(CLI::IsMember({"exact", "interval", "double"}));
  cmd->add_option("--train", args->train,
                  "instead: time the paper's sampled policy gradient on this model (K=2, T=10, M=2000, step 0.5, "
                  "uniform [0,1) logits, seed 1)");
  cmd->add_option("--train-iterations", args->train_iterations, "iterations for --train (default 2000)")
      ->check(CLI::Range(1, 1000000));
  cmd->add_flag("--derivatives", args->derivatives,
                "instead: the certified gradient and Hessian on the first model with a K=2 logits policy, T=2..--horizon-max, "
                "against the jets and the mpmath peer");
  cmd->add_option("--horizon-max", args->horizon_max, "--derivatives: the largest T (default 6)")->check(CLI::Range(2, 12));
  cmd->add_option("--jets-max", args->jets_max, "--derivatives: the largest T timed with the jets too (default 5)")
      ->check(CLI::Range(0, 12));
  cmd->add_option("--peer", args->peer,
                  "--derivatives: the brute-force peer script (default tools/peer_mpmath.py, from the repository root; \"\" for none)");
  cmd->add_option("--peer-max", args->peer_max, "--derivatives: the largest T run by the peer (default 4)")->check(CLI::Range(0, 12));
  cmd->add_option("--peer-digits", args->peer_digits, "--derivatives: the peer's digits (default 40)")->check(CLI::Range(10, 1000));
  cmd->callback([args] {
    run_bench(*args);
    throw CLI::RuntimeError(0);
  });
}

}  // namespace apx::cli

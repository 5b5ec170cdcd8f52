// `apx bench`: sequences per second and classes per second in each arithmetic, on fixed models.
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>

#include <algorithm>

#include "apx/error.hpp"
#include "apx/training.hpp"
#include "apx/random_model.hpp"
#include "cli.hpp"

namespace apx::cli {

void add_bench(CLI::App& app) {
  struct Args {
    int threads = 1;
    bool quick = false;
    int only_case = -1;
    std::string dump;
    std::string only_arith;
    std::string train;
    int train_iterations = 2000;
  };
  auto args = std::make_shared<Args>();
  auto* cmd = app.add_subcommand("bench", "benchmark the engine on fixed seeded models (figures for the README)");
  add_threads_option(cmd, args->threads, "worker threads (default 1)");
  cmd->add_flag("--quick", args->quick, "smaller cases");
  cmd->add_option("--case", args->only_case, "run only this case (0, 1, 2)");
  cmd->add_option("--dump", args->dump, "write each case's model and policy as JSON into this folder, then run");
  cmd->add_option("--arithmetic", args->only_arith, "run only this arithmetic")->check(CLI::IsMember({"exact", "interval", "double"}));
  cmd->add_option("--train", args->train,
                  "instead: time the paper's sampled policy gradient on this model (K=2, T=10, M=2000, step 0.5, "
                  "uniform [0,1) logits, seed 1)");
  cmd->add_option("--train-iterations", args->train_iterations, "iterations for --train (default 2000)")
      ->check(CLI::Range(1, 1000000));
  cmd->callback([args] {
    if (!args->train.empty()) {
      Model m = load_model(args->train);
      Policy structure = zero_logits_policy(m, 2);
      TrainOptions o;
      o.horizon = 10;
      o.samples = 2000;
      o.iterations = args->train_iterations;
      o.threads = args->threads;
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
      std::cout << std::fixed << std::setprecision(3) << "sampled policy gradient on " << args->train
                << " (K=2, T=10, M=2000, " << args->threads << " thread(s))\n"
                << "  median ms per iteration: " << median(all) << " overall, " << median(first)
                << " in the first 100, " << median(last) << " in the last 100\n"
                << "  " << o.iterations << " iterations: " << total << " s; final estimate of H "
                << log.back().entropy << " bits (sampled, double)\n";
      throw CLI::RuntimeError(0);
    }
    struct Case {
      const char* name;
      RandomModelSpec spec;
      int memory, horizon;
      bool logits, hessian;
    };
    std::vector<Case> cases = {
        {"3 states, 3 actions, 2 obs, K=2, T=3, Hessian", {3, 2, 3, 0.2, 12}, 2, 3, false, true},
        {"3 states, 3 actions, 2 obs, K=2, T=6, gradient", {3, 2, 3, 0.2, 12}, 2, args->quick ? 4 : 6, false, false},
        {"4 states, 2 actions, 3 obs, K=1, T=6, H only", {4, 3, 2, 0.3, 12}, 1, args->quick ? 4 : 6, false, false},
    };
    if (!args->dump.empty()) {  // create the folder, as verify --write-counterexamples does
      std::error_code ec;
      std::filesystem::create_directories(args->dump, ec);
      if (ec || !std::filesystem::is_directory(args->dump))
        throw InputError(args->dump, "", "cannot create the folder for --dump", "check the path and permissions");
    }
    std::cout << "apx bench: " << args->threads << " thread(s); seconds and rates are timings on this machine\n";
    std::cout << std::left << std::setw(48) << "case" << std::setw(10) << "arith" << std::setw(8) << "mode"
              << std::right << std::setw(12) << "sequences" << std::setw(10) << "classes" << std::setw(11) << "seconds"
              << std::setw(14) << "seq/s" << std::setw(14) << "classes/s" << "\n";
    for (std::size_t ci = 0; ci < cases.size(); ++ci) {
      const Case& c = cases[ci];
      if (args->only_case >= 0 && static_cast<std::size_t>(args->only_case) != ci) continue;
      Model m = random_model(7, c.spec);
      Policy p = random_policy(11, m, c.memory, c.logits);
      p.file = "(bench)";
      if (!args->dump.empty()) {
        std::string stem = args->dump + "/bench-case" + std::to_string(ci);
        for (const auto& [file, text] : {std::pair{stem + "-model.json", model_to_json(m).dump(1)},
                                         std::pair{stem + "-policy.json", policy_to_json(p, m).dump(1)}}) {
          std::ofstream out(file);
          out << text << "\n";
          if (!out) throw InputError(file, "", "cannot write the file", "check the folder and permissions");
        }
      }
      for (Arithmetic ar : {Arithmetic::Exact, Arithmetic::Interval, Arithmetic::Double})
        for (Mode mode : {Mode::Tree, Mode::Merged}) {
          if (!args->only_arith.empty() && args->only_arith != arithmetic_name(ar)) continue;
          EngineOptions o;
          o.horizon = c.horizon;
          o.arithmetic = ar;
          o.mode = mode;
          o.threads = args->threads;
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
    throw CLI::RuntimeError(0);
  });
}

}  // namespace apx::cli

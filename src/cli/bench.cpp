// `apx bench`: sequences per second and classes per second in each arithmetic, on fixed models.
#include <iomanip>
#include <iostream>

#include "apx/random_model.hpp"
#include "cli.hpp"

namespace apx::cli {

void add_bench(CLI::App& app) {
  struct Args {
    int threads = 1;
    bool quick = false;
  };
  auto args = std::make_shared<Args>();
  auto* cmd = app.add_subcommand("bench", "benchmark the engine on fixed seeded models (figures for the README)");
  cmd->add_option("--threads", args->threads, "worker threads (default 1)");
  cmd->add_flag("--quick", args->quick, "smaller cases");
  cmd->callback([args] {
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
    std::cout << std::left << std::setw(48) << "case" << std::setw(10) << "arith" << std::setw(8) << "mode"
              << std::right << std::setw(12) << "sequences" << std::setw(10) << "classes" << std::setw(11) << "seconds"
              << std::setw(14) << "seq/s" << std::setw(14) << "classes/s" << "\n";
    for (const auto& c : cases) {
      Model m = random_model(7, c.spec);
      Policy p = random_policy(11, m, c.memory, c.logits);
      p.file = "(bench)";
      for (Arithmetic ar : {Arithmetic::Exact, Arithmetic::Interval, Arithmetic::Double})
        for (Mode mode : {Mode::Tree, Mode::Merged}) {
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

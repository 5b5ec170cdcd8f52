// apx: exact verification of active perception with initial-state uncertainty.
#include <csignal>
#include <iostream>

#include "apx/error.hpp"
#include "cli.hpp"

namespace {
void on_sigint(int) { apx::request_interrupt(); }
}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "apx: computes H(S0 | Y), its gradient and Hessian for active perception in hidden Markov models\n"
      "exactly (rational arithmetic, certified logarithms), by enumerating every observation sequence.\n"
      "Exit codes: 0 ok, 1 check failed, 2 bad input, 3 refused as too large, 130 interrupted."};
  app.require_subcommand(1);
  apx::cli::add_exact(app);
  apx::cli::add_prob(app);
  apx::cli::add_bench(app);
  apx::cli::add_verify(app);
  apx::cli::add_check_values(app);
  apx::cli::add_crosscheck(app);
  apx::cli::add_sample(app);
  apx::cli::add_gridworld(app);
  apx::cli::add_train(app);
  apx::cli::add_optimize(app);
  apx::cli::add_gap(app);
  apx::cli::add_beliefs(app);
  std::signal(SIGINT, on_sigint);
  try {
    app.parse(argc, argv);
  } catch (const CLI::RuntimeError& e) {
    return e.get_exit_code();
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    // One line, like every other error.
    std::cerr << "apx: error: " << e.what() << " (fix: see apx --help, or apx COMMAND --help)\n";
    return 2;
  } catch (const apx::InputError& e) {
    apx::cli::finish_progress();
    std::cerr << "apx: error: " << e.what() << "\n";
    return 2;
  } catch (const apx::WorkRefused& e) {
    apx::cli::finish_progress();
    std::cerr << "apx: refused: " << e.what() << "\n";
    return 3;
  } catch (const apx::Interrupted&) {
    apx::cli::finish_progress();
    std::cerr << "apx: interrupted\n";
    return 130;
  } catch (const std::exception& e) {
    apx::cli::finish_progress();
    std::cerr << "apx: internal error: " << e.what() << "\n";
    return 4;
  }
  return 0;
}

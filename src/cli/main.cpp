// apx: exact verification of active perception with initial-state uncertainty.
#include <algorithm>
#include <chrono>
#include <thread>
#include <csignal>
#include <cstdint>
#include <string>
#include <vector>
#include <iostream>
#include <new>

#include "apx/common/error.hpp"
#include "apx/runtime/ranks.hpp"
#include "apx/runtime/run_control.hpp"
#include "apx/version.hpp"
#include "cli.hpp"

namespace {
void on_sigint(int) { apx::request_interrupt(); }

// Over MPI ranks, rank 0 alone prints; the others keep their standard error for what may have
// failed on that rank alone (a refusal, an internal error), marked with the rank.
std::streambuf* rank_stderr = nullptr;
struct NullBuffer : std::streambuf {
  int overflow(int c) override { return c; }
} null_buffer;
void quiet_other_ranks() {
  if (apx::ranks::rank() == 0) return;
  std::cout.rdbuf(&null_buffer);
  rank_stderr = std::cerr.rdbuf(&null_buffer);
  if (!std::freopen("/dev/null", "w", stdout)) std::cout.setstate(std::ios::badbit);
}
std::ostream& local_failure() {
  if (rank_stderr) {
    std::cerr.rdbuf(rank_stderr);
    std::cerr << "[rank " << apx::ranks::rank() << "] ";
  }
  return std::cerr;
}
int run(int argc, char** argv);

std::size_t edit_distance(const std::string& a, const std::string& b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diag = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diag + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diag = up;
    }
  }
  return row[b.size()];
}

// "apx exakt": CLI11 would only say that a subcommand is required; name the word and the
// nearest command instead.
void check_command_word(CLI::App& app, int argc, char** argv) {
  if (argc < 2 || argv[1][0] == '-') return;
  const std::string word = argv[1];
  std::string nearest;
  std::vector<std::string> all;
  std::size_t best = SIZE_MAX;
  for (const CLI::App* sub : app.get_subcommands({})) {
    const std::string& name = sub->get_name();
    if (name == word) return;
    all.push_back(name);
    const std::size_t d = edit_distance(word, name);
    if (d < best) best = d, nearest = name;
  }
  throw apx::InputError("", "", "unknown command \"" + word + "\"",
                        (best <= 3 ? "did you mean \"" + nearest + "\"? " : std::string()) + "the commands are " + CLI::detail::join(all, ", "));
}
}  // namespace

// Over MPI ranks a failure ends every rank (a rank that failed alone would leave the others
// waiting in an exchange); one process exits as usual.
int main(int argc, char** argv) {
  apx::ranks::start(&argc, &argv);
  quiet_other_ranks();
  const int code = run(argc, argv);
  std::cout.flush();
  if (code != 0 && apx::ranks::size() > 1) {
    // a failure every rank meets (a bad option) is rank 0's to tell: the others give it time
    if (apx::ranks::rank() != 0) std::this_thread::sleep_for(std::chrono::seconds(2));
    apx::ranks::abort(code);
  }
  apx::ranks::stop();
  return code;
}

namespace {
int run(int argc, char** argv) {
  const std::string exit_codes = "Exit codes: 0 ok, 1 check failed, 2 bad input, 3 refused as too large, 130 interrupted.";
  CLI::App app{
      "apx: computes H(S0 | Y), its gradient and Hessian for active perception in hidden Markov models\n"
      "exactly (rational arithmetic, certified logarithms), by enumerating every observation sequence.\n" +
      exit_codes};
  app.set_version_flag("--version", std::string("apx ") + apx::version());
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
  apx::cli::add_import(app);
  apx::cli::add_export(app);
  apx::cli::add_manual(app, exit_codes);
  apx::throw_on_gmp_allocation_failure();
  std::signal(SIGINT, on_sigint);
  apx::set_warning_sink([](const std::string& raw) { std::cerr << "warning: " << apx::cli::with_flags(raw) << "\n"; });
  try {
    check_command_word(app, argc, argv);
    app.parse(argc, argv);
  } catch (const CLI::RuntimeError& e) {
    return e.get_exit_code();
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    // One line, like every other error.
    std::cerr << "apx: error: " << e.what() << " (fix: see apx --help, or apx COMMAND --help)\n";
    return 2;
  } catch (const apx::InputError& e) {
    apx::cli::finish_progress();
    std::cerr << "apx: error: " << apx::cli::with_flags(e.raw()) << "\n";
    return 2;
  } catch (const apx::WorkRefused& e) {
    apx::cli::finish_progress();
    local_failure() << "apx: refused: " << apx::cli::with_flags(e.raw()) << "\n";
    return 3;
  } catch (const apx::Interrupted&) {
    apx::cli::finish_progress();
    std::cerr << "apx: interrupted\n";
    return 130;
  } catch (const std::bad_alloc&) {
    // an allocation past the memory guards' estimates (a worker's is rethrown on the main thread)
    apx::cli::finish_progress();
    local_failure() << "apx: refused: out of memory (" << static_cast<long long>(apx::memory_available() / 1048576)
              << " MiB available to this process) (fix: lower the horizon or --max-memory, or raise the limit)\n";
    return 3;
  } catch (const std::exception& e) {
    apx::cli::finish_progress();
    local_failure() << "apx: internal error: " << e.what() << "\n";
    return 4;
  }
  return 0;
}
}  // namespace

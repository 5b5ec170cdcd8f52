// Checkpoints of long runs (--checkpoint FILE, --resume): the units completed so far, recorded
// whole (write_file_whole) after each unit, with fingerprints of every input, so that a resumed
// run continues the same computation and a checkpoint of another one is refused by name.
#pragma once
#include <chrono>
#include <map>
#include <mutex>
#include <nlohmann/json.hpp>
#include <string>

#include "apx/runtime/run_control.hpp"

namespace CLI {
class App;
}

namespace apx::cli {

// FNV-1a (64 bits) of a text, as 16 hex digits: an input's fingerprint (a check against
// resuming with the wrong input, not a cryptographic hash).
std::string fingerprint(const std::string& text);

// A double as a checkpoint keeps it: C99 hexadecimal ("0x1.8p+1", "inf", "nan"), so that the
// same double comes back, bit for bit (read_checkpoint_double also takes an exact decimal).
std::string checkpoint_double(double x);
double read_checkpoint_double(const nlohmann::json& value, const std::string& file, const std::string& where);

// Writes {"format": "apx-checkpoint/1", "command", "inputs", "state"} to `file`, whole.
void save_checkpoint(const std::string& file, const std::string& command, const nlohmann::json& inputs,
                     const nlohmann::json& state);

// The state of the checkpoint in `file`, after checking that it is one of `command` with these
// `inputs` (name -> fingerprint or value): any difference is an InputError naming the input.
nlohmann::json load_checkpoint(const std::string& file, const std::string& command, const nlohmann::json& inputs);

// The --checkpoint FILE and --resume options of `command`, declared once.
struct CheckpointArgs {
  std::string file;
  bool resume = false;
};
// `unit`: what is recorded ("iterations", "policies", "horizons"); `note`: what of the output
// may differ (" (the seconds column aside)"); `when`: how often.
void add_checkpoint_options(CLI::App* cmd, CheckpointArgs& a, const std::string& unit, const std::string& note = "",
                            const std::string& when = "at most once a second, and on Ctrl-C");

// One run's checkpoint: checks the options (--resume needs --checkpoint; the file can be
// written) at construction; state() is the saved state when resuming (null otherwise).
class Checkpoint {
 public:
  Checkpoint(const CheckpointArgs& a, std::string command, nlohmann::json inputs);
  bool enabled() const { return !file_.empty(); }
  const nlohmann::json& state() const { return state_; }
  const std::string& file() const { return file_; }
  // Saves `state` when a second has passed since the last save (always with force); the
  // state is made only then.
  template <class MakeState>
  void save(MakeState&& make_state, bool force = false) {
    if (!enabled()) return;
    const auto now = std::chrono::steady_clock::now();
    if (!force && now - last_save_ < std::chrono::seconds(1)) return;
    save_checkpoint(file_, command_, inputs_, make_state());
    last_save_ = now;
  }
  // On Ctrl-C: saves the state and says how far the run got (`done`: "12 of 40 policies").
  template <class MakeState>
  void save_interrupted(MakeState&& make_state, const std::string& done) {
    save(std::forward<MakeState>(make_state), true);
    tell_interrupted(done);
  }

 private:
  void tell_interrupted(const std::string& done) const;

  std::string file_, command_;
  nlohmann::json inputs_, state_;
  std::chrono::steady_clock::time_point last_save_ = std::chrono::steady_clock::now();
};

// Bounds mode's per-level checkpoints (apx exact --mode bounds, apx optimize): FILE holds the
// inputs (refused by name when they differ) and the levels each pass has built; the passes'
// states are beside it, in FILE.lower and FILE.upper (FILE.double uncertified), written by the
// engine (LevelCheckpoint).
class LevelCheckpoints {
 public:
  LevelCheckpoints(const CheckpointArgs& a, std::string command, nlohmann::json inputs);
  // The engine's side: file, tag (the inputs' fingerprint), resume, and a record of each level.
  LevelCheckpoint engine();
  // On Ctrl-C: says how far each pass got.
  void interrupted();

 private:
  nlohmann::json state() const;
  Checkpoint checkpoint_;
  std::string tag_;
  bool resume_;
  std::mutex mutex_;  // the passes record their levels from their own threads
  std::map<std::string, int> built_;
  int levels_ = 0;
};

}  // namespace apx::cli

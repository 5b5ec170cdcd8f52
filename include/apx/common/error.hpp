// Errors of the library, in its own terms. A message names an option of a request structure
// as {name} (EngineOptions::max_work: {max_work}) and a setting as {name value} ({mode bounds});
// what() reads them as the library's names ("max_work", "mode = bounds"), and a front end maps
// them to its own (the CLI: "--max-work", "--mode bounds") with render_options.
#pragma once
#include <functional>
#include <stdexcept>
#include <string>

namespace apx {

// `text` with every {name} and {name value} replaced by name_of(name, value) (value empty for
// {name}); "{{" stands for a literal brace. Names are [a-z][a-z0-9_]*.
std::string render_options(const std::string& text,
                           const std::function<std::string(const std::string& name, const std::string& value)>& name_of);
// The library's reading: "max_work", "mode = bounds".
std::string library_terms(const std::string& text);
// User text (file names) made safe to embed in a message: braces doubled.
std::string escape_braces(const std::string& text);

// Every problem the library reports: the message with its option references (raw()), read in
// the library's terms by what().
struct Error : std::runtime_error {
  explicit Error(const std::string& raw) : std::runtime_error(library_terms(raw)), raw_(raw) {}
  const std::string& raw() const { return raw_; }

 private:
  std::string raw_;
};

// Errors in user input: one line naming the file, the JSON path and the fix; exit code 2.
struct InputError : Error {
  InputError(const std::string& file, const std::string& json_path, const std::string& what, const std::string& fix = "")
      : Error(compose(file, json_path, what, fix)) {}
  static std::string compose(const std::string& file, const std::string& path, const std::string& what,
                             const std::string& fix) {
    // "FILE: at /json/path: ..." for files, "option {horizon}: ..." for an option
    std::string s;
    if (!file.empty())
      s = escape_braces(file) + (path.empty() ? "" : ": at " + escape_braces(path));
    else if (path.rfind("{", 0) == 0 || path.rfind("--", 0) == 0)  // an option: the library's or a front end's
      s = "option " + path;
    else
      s = path.empty() ? std::string("input") : "at " + escape_braces(path);
    s += ": " + what;
    if (!fix.empty()) s += " (fix: " + fix + ")";
    return s;
  }
};

// Work that would not fit the budget, refused before it starts (or when a live guard trips).
struct WorkRefused : Error {
  using Error::Error;
};

// The user's wall-clock limit ({max_seconds}) reached while running: the only outcome that
// depends on the machine's speed, so nothing (auto mode's fallback included) decides on it.
struct TimeLimitReached : WorkRefused {
  using WorkRefused::WorkRefused;
};
// A step with more distinct beliefs than the budget allows (too_many_beliefs): a policy's H is
// then bounded from the levels that fit (engine.hpp: EngineOptions::gap) rather than refused.
struct BeliefsOverBudget : WorkRefused {
  using WorkRefused::WorkRefused;
  int fitting = -1;  // the horizon that fits (its levels were built)
};

// The message of a run stopped at {max_seconds}.
std::string time_limit_message(const std::string& what, int horizon, double seconds, double max_seconds);
// The refusal of a step with more distinct beliefs than {option} allows (bounds mode, the
// optimum's inductions), named as `what` in its caller's words ("bounds mode's enumeration" for
// a policy's H, "backward induction" for the optimum): the step's `count` when `counted` (else
// it is only known to exceed `limit`), on one MPI rank when `per_rank`, and the horizon that fits.
BeliefsOverBudget too_many_beliefs(const std::string& what, int horizon, int step, double count, bool counted, double limit,
                                   const std::string& option, bool per_rank, int fitting);

// Ctrl-C: the engine stops at the next check and unwinds cleanly.
struct Interrupted : std::runtime_error {
  Interrupted() : std::runtime_error("interrupted") {}
};

// Warnings (a row renormalised on request): one line, with option references as in errors.
// By default printed to stderr as "warning: " + library_terms(text); a front end may take them.
void warn(const std::string& text);
void set_warning_sink(std::function<void(const std::string& raw)> sink);

}  // namespace apx

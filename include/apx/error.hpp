// Errors in user input: one line naming the file, the JSON path and the fix; exit code 2.
#pragma once
#include <stdexcept>
#include <string>

namespace apx {

struct InputError : std::runtime_error {
  InputError(const std::string& file, const std::string& json_path, const std::string& what,
             const std::string& fix = "")
      : std::runtime_error(compose(file, json_path, what, fix)) {}
  static std::string compose(const std::string& file, const std::string& path,
                             const std::string& what, const std::string& fix) {
    // "FILE: at /json/path: ..." for files, "option --horizon: ..." for the command line
    std::string s;
    if (!file.empty())
      s = file + (path.empty() ? "" : ": at " + path);
    else if (path.rfind("--", 0) == 0)
      s = "option " + path;
    else
      s = path.empty() ? std::string("input") : "at " + path;
    s += ": " + what;
    if (!fix.empty()) s += " (fix: " + fix + ")";
    return s;
  }
};

// Work that would not fit the budget, refused before it starts (or when a live guard trips).
struct WorkRefused : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// Ctrl-C: the engine stops at the next check and unwinds cleanly.
struct Interrupted : std::runtime_error {
  Interrupted() : std::runtime_error("interrupted") {}
};

}  // namespace apx

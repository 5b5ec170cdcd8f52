// The options the CLI and Python share, declared once: per command, each option's name, kind,
// range, default and help. The CLI's flags are made from this table (src/cli/options.cpp:
// add_table_option), the Python module's defaults and checks are read from it
// (python/module/common.hpp), and python/tests/test_options.py compares every entry with what
// `apx CMD --help` and the Python functions' signatures show, so the two cannot disagree.
// Light: no other apx header.
#pragma once
#include <string>
#include <vector>

namespace apx::options {

enum class Kind {
  Integer,  // digits, within [min, max]
  Number,   // a finite decimal, within the range
  Choice,   // one of `choices`
  Flag,     // a switch, off by default
};

struct Spec {
  std::string command;  // the CLI's subcommand ("exact", "check-values"; "*": every command's); Python's function is its name with '_'
  std::string name;     // Python's keyword; the CLI's flag is --name with '-' for '_' unless `flag` says otherwise
  Kind kind = Kind::Number;
  double min = 0, max = 0;     // Integer, Number
  bool min_open = false;       // (min, max] rather than [min, max]
  bool max_open = false;       // [min, max) rather than [min, max]
  bool zero_means_none = false;  // 0 is allowed besides the range: no limit
  std::string fallback;        // the default, as text ("5e6", "auto", "0"; "false" for a flag)
  std::vector<std::string> choices;
  std::string help;
  std::string flag;  // the CLI's flag with its aliases ("--samples,-M"), when not --name

  std::string cli_flag() const;  // "--max-work" (the long form only)
  std::string range_text() const;  // "a finite number > 0", "an integer in [1, 4096]", "auto, tree, merged or bounds"
};

// Every shared option, in the order of the commands' --help.
const std::vector<Spec>& table();
// One entry: the command's own, else the one every command shares (command "*"); std::logic_error
// when the table has neither (a front end asking for an option it does
// not declare is a bug).
const Spec& find(const std::string& command, const std::string& name);

// What is wrong with `text` as a value of the option ("" when it fits): the CLI's check.
std::string problem(const Spec& s, const std::string& text);
// The library's checks (the Python module's): an InputError naming {name} unless the value fits.
void check(const std::string& command, const std::string& name, double value);
void check(const std::string& command, const std::string& name, const std::string& value);

// The default as a value.
double default_number(const std::string& command, const std::string& name);
std::string default_text(const std::string& command, const std::string& name);

}  // namespace apx::options

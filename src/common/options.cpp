// The shared option table (options.hpp) and its checks.
#include "apx/common/options.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <optional>
#include <stdexcept>

#include "apx/common/error.hpp"
#include "apx/numbers/rational.hpp"

namespace apx::options {

namespace {
constexpr double kUnbounded = 1e308;

Spec choice(const char* command, const char* name, std::vector<std::string> choices, const char* fallback, const char* help,
            const char* flag = "") {
  Spec s;
  s.command = command, s.name = name, s.kind = Kind::Choice, s.choices = std::move(choices), s.fallback = fallback, s.help = help,
  s.flag = flag;
  return s;
}
Spec integer(const char* command, const char* name, double min, double max, const char* fallback, const char* help,
             const char* flag = "") {
  Spec s;
  s.command = command, s.name = name, s.kind = Kind::Integer, s.min = min, s.max = max, s.fallback = fallback, s.help = help,
  s.flag = flag;
  return s;
}
// a finite number > 0 (with zero_means_none: >= 0, 0 for no limit)
Spec positive(const char* command, const char* name, const char* fallback, const char* help, bool zero_means_none = false) {
  Spec s;
  s.command = command, s.name = name, s.kind = Kind::Number, s.min = 0, s.max = kUnbounded, s.min_open = true,
  s.zero_means_none = zero_means_none, s.fallback = fallback, s.help = help;
  return s;
}
Spec flag(const char* command, const char* name, const char* help) {
  Spec s;
  s.command = command, s.name = name, s.kind = Kind::Flag, s.fallback = "false", s.help = help;
  return s;
}
Spec log_base(const char* command, const char* what = "") {
  return choice(command, "log_base", {"2", "e"}, "2", (std::string("2 (bits) or e (nats)") + what).c_str());
}
Spec max_seconds(const char* command) {
  return positive(command, "max_seconds", "0",
                  "stop the run (exit 3) once it has taken this many seconds of wall time (default 0: no limit); plans "
                  "and refusals never depend on time, only this limit does",
                  true);
}
Spec threads(const char* command, double min, const char* fallback, const char* help) {
  return integer(command, "threads", min, 4096, fallback, help);
}
Spec seed(const char* command, const char* help) { return integer(command, "seed", 0, 18446744073709551615.0, "1", help); }

std::vector<Spec> make_table() {
  std::vector<Spec> t;
  // every command's, unless it has its own entry
  t.push_back(log_base("*"));
  t.push_back(max_seconds("*"));
  // apx exact, apx.exact
  t.push_back(flag("exact", "hessian", "also compute the Hessian"));
  t.push_back(log_base("exact"));
  t.push_back(choice("exact", "arithmetic", {"auto", "exact", "interval", "double"}, "auto",
                     "auto (default: exact for rational policies, else interval), exact, interval (certified), double (uncertified)"));
  t.push_back(choice("exact", "mode", {"auto", "tree", "merged", "bounds"}, "auto",
                     "auto (default: tree for small runs, else merged, as the probe's counts project them; bounds when those "
                     "are projected past --max-work classes or 4e10 bytes of classes built, and no posterior table or exact "
                     "arithmetic is asked), "
                     "merged (histories with proportional futures merge), tree (depth first), bounds (H, the gradient "
                     "and the Hessian; interval or double: two passes in doubles rounded down and up, enclosures of about "
                     "1e-12; fastest at scale)"));
  t.push_back(threads("exact", 0, "0", "worker threads (default 0: every core)"));
  t.push_back(positive("exact", "width", "1e-25", "target width of the entropy enclosure for --arithmetic auto (default 1e-25)"));
  t.push_back(positive("exact", "max_work", "5e6", "refuse runs over this many node expansions or classes (default 5e6)"));
  t.push_back(max_seconds("exact"));
  t.push_back(positive("exact", "gap", "1e-6",
                       "past the horizon that fits (and at --horizon inf) H is bounded from the levels that fit: stop once "
                       "upper - lower is at most this, in the unit of --log-base (default 1e-6; 0: go on to the horizon or "
                       "the budget)",
                       true));
  // apx optimize, apx.optimize
  t.push_back(choice("optimize", "arithmetic", {"auto", "exact", "interval", "double"}, "auto",
                     "auto (default: exact when short exact runs project its rational beliefs within 100 MB, else interval), "
                     "exact (rational beliefs, certified logarithms), interval (certified: two inductions in doubles "
                     "rounded down and up) or double (uncertified)"));
  t.push_back(log_base("optimize"));
  t.push_back(positive("optimize", "max_beliefs", "5e6", "refuse beyond this many distinct beliefs at a step (default 5e6)"));
  t.push_back(max_seconds("optimize"));
  t.push_back(threads("optimize", 1, "2", "interval: 2 runs the lower and upper inductions side by side (default 2)"));
  // apx sample, apx.sample
  t.push_back(integer("sample", "samples", 1, 1e8, "2000", "trajectories per batch (default 2000)", "--samples,-M"));
  t.push_back(seed("sample", "seed (batch b uses seed + b; default 1)"));
  t.push_back(threads("sample", 1, "1", "worker threads (default 1)"));
  t.push_back(log_base("sample"));
  // apx train, apx.train
  t.push_back(integer("train", "memory", 0, 8, "2", "memory K of the policy (default 2)", "--memory,-K"));
  t.push_back(integer("train", "samples", 1, 1e8, "2000", "trajectories per iteration (default 2000)", "--samples,-M"));
  t.push_back(positive("train", "step", "0.5", "step size eta (default 0.5)"));
  t.push_back(integer("train", "iterations", 0, 1e8, "2000", "iterations (default 2000)", "--iterations,-N"));
  t.push_back(seed("train", "seed of the initial logits and of every iteration's samples (default 1)"));
  t.push_back(choice("train", "gradient", {"sampled", "exact"}, "sampled",
                     "sampled (the paper's estimator; default) or exact (the engine, doubles)"));
  t.push_back(threads("train", 1, "1", "worker threads (default 1; results do not depend on it)"));
  t.push_back(log_base("train"));
  // apx verify, apx.verify
  t.push_back(seed("verify", "seed of the random case family (default 1)"));
  t.push_back(integer("verify", "cases", 0, 1e5, "60", "random cases (default 60)"));
  t.push_back(integer("verify", "general_cases", 0, 1e5, "30",
                      "random general POMDPs (transitions that depend on the action) for the claims whose statement "
                      "carries over to them (default 30)"));
  t.push_back(choice("verify", "model_class", {"paper", "general", "both"}, "both",
                     "which model class to check on: paper (one transition matrix, as the paper states its claims), "
                     "general (general POMDPs, for the claims that carry over), or both (default)",
                     "--class"));
  t.push_back(integer("verify", "max_horizon", 0, 6, "3", "largest horizon of the random cases (default 3)"));
  // apx check-values, apx.check_values
  t.push_back(positive("check-values", "tolerance", "1e-12", "largest absolute error accepted (default 1e-12)"));
  t.push_back(log_base("check-values"));
  // apx import pomdp|drn, apx.Model.import_pomdp|import_drn
  Spec tol = positive("import", "rationalize", "",
                      "replace each number by the simplest fraction within TOL, in [0, 1) (0.15000000000000002 -> 3/20 "
                      "for 1e-9); a row the file gives within TOL of summing to 1 then sums to exactly 1 (the remainder "
                      "goes to the entry it moves least, reported); by default every decimal is read exactly");
  tol.min_open = false, tol.max = 1, tol.max_open = true;
  t.push_back(tol);
  t.push_back(flag("import", "normalize", "divide each row (start, T, O) by its exact sum, saying how much changed"));
  return t;
}

std::string number_text(double x) {
  std::ostringstream s;
  s << x;
  return s.str();
}

bool in_range(const Spec& s, const Rational& v) {
  if (s.zero_means_none && v == 0) return true;
  const Rational lo(s.min), hi(s.max);
  return (s.min_open ? v > lo : v >= lo) && (s.max >= kUnbounded || (s.max_open ? v < hi : v <= hi));
}
}  // namespace

std::string Spec::cli_flag() const {
  if (!flag.empty()) return flag.substr(0, flag.find(','));
  std::string f = "--" + name;
  std::replace(f.begin(), f.end(), '_', '-');
  return f;
}

std::string Spec::range_text() const {
  switch (kind) {
    case Kind::Flag:
      return "a switch";
    case Kind::Choice: {
      std::string text;
      for (std::size_t i = 0; i < choices.size(); ++i)
        text += (i == 0 ? "" : i + 1 == choices.size() ? " or " : ", ") + choices[i];
      return text;
    }
    case Kind::Integer:
      return "an integer in [" + number_text(min) + ", " + number_text(max) + "]";
    case Kind::Number:
      break;
  }
  std::string text = "a finite number ";
  if (max >= kUnbounded)
    text += (min_open && !(zero_means_none && min == 0) ? "> " : ">= ") + number_text(min);
  else
    text += "in " + std::string(min_open ? "(" : "[") + number_text(min) + ", " + number_text(max) + (max_open ? ")" : "]");
  return text + (zero_means_none ? " (0: no limit)" : "");
}

const std::vector<Spec>& table() {
  static const std::vector<Spec> t = make_table();
  return t;
}

const Spec& find(const std::string& command, const std::string& name) {
  for (const std::string& c : {command, std::string("*")})
    for (const Spec& s : table())
      if (s.command == c && s.name == name) return s;
  throw std::logic_error("options: no option " + name + " of " + command + " in the table");
}

std::string problem(const Spec& s, const std::string& text) {
  const std::string must = "must be " + s.range_text() + ", found \"" + excerpt(text) + "\"";
  switch (s.kind) {
    case Kind::Flag:
      return "";
    case Kind::Choice:
      return std::find(s.choices.begin(), s.choices.end(), text) != s.choices.end() ? "" : must;
    case Kind::Integer: {
      const bool digits = !text.empty() && text.size() <= 20 && std::all_of(text.begin(), text.end(), [](char c) { return c >= '0' && c <= '9'; });
      return digits && in_range(s, Rational(text)) ? "" : must;
    }
    case Kind::Number: {
      const std::optional<Rational> v = parse_rational(text);
      return v && in_range(s, *v) ? "" : must;
    }
  }
  return must;
}

void check(const std::string& command, const std::string& name, double value) {
  const Spec& s = find(command, name);
  const bool fits = std::isfinite(value) && (s.kind != Kind::Integer || value == std::floor(value)) && in_range(s, Rational(value));
  if (!fits) throw InputError("", "{" + name + "}", "must be " + s.range_text() + ", found " + number_text(value));
}

void check(const std::string& command, const std::string& name, const std::string& value) {
  const Spec& s = find(command, name);
  const std::string p = problem(s, value);
  if (!p.empty()) throw InputError("", "{" + name + "}", p);
}

double default_number(const std::string& command, const std::string& name) {
  const Spec& s = find(command, name);
  if (s.kind != Kind::Integer && s.kind != Kind::Number) throw std::logic_error("options: " + name + " is not a number");
  return s.fallback.empty() ? 0.0 : std::stod(s.fallback);
}

std::string default_text(const std::string& command, const std::string& name) { return find(command, name).fallback; }

}  // namespace apx::options

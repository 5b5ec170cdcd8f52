#include "observe_act.hpp"

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <nlohmann/json.hpp>

#include "apx/common/error.hpp"

namespace apx {

namespace {
using Integer = boost::multiprecision::mpz_int;
Integer floor_of(const Rational& q) {
  Integer n = boost::multiprecision::numerator(q), d = boost::multiprecision::denominator(q), f;
  mpz_fdiv_q(f.backend().data(), n.backend().data(), d.backend().data());
  return f;
}
}  // namespace

// The continued-fraction walk: while [lo, hi] holds no integer, both ends share the integer part
// f, and the simplest x = f + 1/y has the simplest y in [1/(hi - f), 1/(lo - f)].
Rational simplest_rational_within(const Rational& x, const Rational& tol) {
  Rational lo = x - tol, hi = x + tol;
  const bool negative = hi < 0;
  if (negative) std::swap(lo, hi), lo = -lo, hi = -hi;
  if (lo <= 0) return 0;
  std::vector<Integer> terms;
  Rational tail;
  for (;;) {
    const Integer f = floor_of(lo);
    if (Rational(f) == lo) {
      tail = Rational(f);
      break;
    }
    if (Rational(f + 1) <= hi) {
      tail = Rational(f + 1);
      break;
    }
    terms.push_back(f);
    Rational next_lo = 1 / (hi - Rational(f)), next_hi = 1 / (lo - Rational(f));
    lo = next_lo;
    hi = next_hi;
  }
  for (auto it = terms.rbegin(); it != terms.rend(); ++it) tail = Rational(*it) + 1 / tail;
  return negative ? Rational(-tail) : tail;
}

std::string dummy_observation_name(const std::vector<std::string>& file_observations) {
  std::string name = "none";
  while (std::find(file_observations.begin(), file_observations.end(), name) != file_observations.end()) name += "'";
  return name;
}

namespace importers {


std::string Where::text() const {
  if (line == 0) return "";
  return "line " + std::to_string(line) + (column > 0 ? ", column " + std::to_string(column) : "");
}

Rational NumberReader::probability(const std::string& text, const Where& at, const std::string& what) const {
  RationalError why = RationalError::None;
  auto v = parse_rational(text, &why);
  if (!v)
    throw InputError(file_, at.text(),
                     "expected " + what + " (a probability), found '" + excerpt(text) + "'" +
                         (why == RationalError::TooLarge ? " (too long, or its exponent is out of range)" : ""),
                     "write a decimal such as 0.25, an integer, or a fraction such as 1/3");
  if (*v < 0)
    throw InputError(file_, at.text(), what + " is negative (" + excerpt(text) + ")", "probabilities are >= 0");
  if (options_.rationalize) {
    Rational r = simplest_rational_within(*v, *options_.rationalize);
    record_change(abs(r - *v), at);
    return r;
  }
  return *v;
}

void NumberReader::record_change(const Rational& change, const Where& at) const {
  if (change > report_.largest_change) {
    report_.largest_change = change;
    report_.largest_change_at = at.text();
  }
}

void ObserveActPomdp::resize() {
  const std::size_t N = states.size(), A = actions.size(), Z = observations.size();
  t.assign(A, std::vector<std::vector<Rational>>(N, std::vector<Rational>(N, Rational(0))));
  o.assign(A, std::vector<std::vector<Rational>>(N, std::vector<Rational>(Z, Rational(0))));
  t_at.assign(A, std::vector<Where>(N));
  o_at.assign(A, std::vector<Where>(N));
}

namespace {
std::string approximately(const Rational& q) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.12g", q.convert_to<double>());
  return buf;
}

void check_row(std::vector<Rational>& row, const std::string& file, const Where& at, const std::string& what,
               const ImportOptions& options, ImportReport& report) {
  Rational sum = 0;
  for (const auto& v : row) sum += v;
  if (sum == 1) return;
  if (sum == 0)
    throw InputError(file, at.text(), what + " is all zeros (or never given)" + (at.line == 0 ? " in the whole file" : ""),
                     "give the row; entries left out are 0");
  if (options.normalize) {
    Rational change = 0;
    for (auto& v : row) {
      Rational w = v / sum;
      change = std::max(change, Rational(abs(w - v)));
      v = w;
    }
    if (change > report.largest_change) {
      report.largest_change = change;
      report.largest_change_at = at.text();
    }
    return;
  }
  throw InputError(file, at.text(),
                   what + " sums to " + sum.str() + " (about " + approximately(sum) + "), not exactly 1",
                   "correct the numbers, or pass {rationalize 1e-6} to read each number as the simplest fraction "
                   "within 1e-6 (0.333333 -> 1/3), or {normalize} to divide each row by its exact sum");
}
}  // namespace

void check_rows(ObserveActPomdp& p, const ImportOptions& options, ImportReport& report) {
  check_row(p.start, p.file, p.start_at, "the start distribution", options, report);
  for (std::size_t a = 0; a < p.actions.size(); ++a)
    for (std::size_t s = 0; s < p.states.size(); ++s)
      check_row(p.t[a][s], p.file, p.t_at[a][s],
                "the transition row T(.|" + p.states[s] + ", " + p.actions[a] + ")", options, report);
  for (std::size_t a = 0; a < p.actions.size(); ++a)
    for (std::size_t s = 0; s < p.states.size(); ++s)
      check_row(p.o[a][s], p.file, p.o_at[a][s],
                "the observation row O(.|" + p.actions[a] + ", " + p.states[s] + ")", options, report);
}

Model two_step_model(const ObserveActPomdp& p, ImportReport& report) {
  const int N = static_cast<int>(p.states.size()), A = static_cast<int>(p.actions.size()),
            Z = static_cast<int>(p.observations.size());
  report.file_states = N;
  report.file_actions = A;
  report.file_observations = Z;
  report.first_observe_step = p.observe_first ? 0 : 1;
  Model m;
  m.file = p.file;
  m.actions = p.actions;
  m.observations = p.observations;
  m.observations.push_back(dummy_observation_name(p.observations));
  const int dummy = Z;
  // act states 0..N-1; then, per file state s', one observe state per distinct row O(.|a, s')
  for (int s = 0; s < N; ++s) m.states.push_back(p.states[s]);
  std::vector<std::vector<int>> observe_state(static_cast<std::size_t>(N), std::vector<int>(static_cast<std::size_t>(A)));
  std::vector<std::pair<int, int>> observe_row;  // (action whose row it is, state)
  for (int s = 0; s < N; ++s) {
    std::vector<std::vector<int>> groups;  // actions with equal rows, in file order
    for (int a = 0; a < A; ++a) {
      auto g = std::find_if(groups.begin(), groups.end(), [&](const std::vector<int>& x) { return p.o[x[0]][s] == p.o[a][s]; });
      if (g == groups.end()) groups.push_back({a});
      else g->push_back(a);
    }
    for (const auto& g : groups) {
      std::string name = p.states[s] + "@";
      if (groups.size() == 1) {
        name += "*";
      } else {
        for (std::size_t i = 0; i < g.size(); ++i) name += (i ? "|" : "") + p.actions[g[i]];
      }
      while (std::find(m.states.begin(), m.states.end(), name) != m.states.end()) name += "'";
      for (int a : g) observe_state[s][a] = static_cast<int>(m.states.size());
      observe_row.emplace_back(g[0], s);
      m.states.push_back(name);
    }
  }
  const int M = static_cast<int>(m.states.size());
  m.initial.assign(static_cast<std::size_t>(M), Rational(0));
  for (int s = 0; s < N; ++s) {
    if (p.start[s] == 0) continue;
    // DRN observes s_0 first: its observe state (rows there do not depend on the action)
    m.initial[p.observe_first ? observe_state[s][0] : s] = p.start[s];
  }
  m.transition_by_action.assign(static_cast<std::size_t>(A),
                                std::vector<std::vector<Rational>>(M, std::vector<Rational>(M, Rational(0))));
  m.emission.assign(static_cast<std::size_t>(M),
                    std::vector<std::vector<Rational>>(A, std::vector<Rational>(Z + 1, Rational(0))));
  for (int a = 0; a < A; ++a) {
    for (int s = 0; s < N; ++s) {
      m.emission[s][a][dummy] = 1;
      for (int u = 0; u < N; ++u)
        if (p.t[a][s][u] != 0) m.transition_by_action[a][s][observe_state[u][a]] = p.t[a][s][u];
    }
    for (int k = N; k < M; ++k) {
      const auto [row_action, u] = observe_row[k - N];
      m.transition_by_action[a][k][u] = 1;  // back to the act state, whatever the action
      for (int z = 0; z < Z; ++z) m.emission[k][a][z] = p.o[row_action][u][z];
    }
  }
  // apx's own loader checks what the mapping built
  return model_from_json(model_to_json(m), p.file);
}

Model finish(ObserveActPomdp& p, const ImportOptions& options, ImportReport& report) {
  check_rows(p, options, report);
  report.notes.push_back(p.observe_first
                             ? "timing: each file step is two apx steps (observe the state, then act); the file's horizon T "
                               "(observations of s_0..s_T) is apx's --horizon 2T"
                             : "timing: each file step is two apx steps (act, then observe the new state); the file's "
                               "horizon T (observations z_1..z_T) is apx's --horizon 2T-1");
  return two_step_model(p, report);
}

}  // namespace importers
}  // namespace apx

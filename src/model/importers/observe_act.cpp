#include "observe_act.hpp"

#include <mpfr.h>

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

namespace {
// q in decimal with `digits` significant digits, rounded from the exact value, the exponent
// written as options are ("3.33e-7"). MPFR, not a double: a row can be 1e-400 from 1
// (exponents up to 1e5 are read).
std::string significant_digits(const Rational& q, int digits) {
  mpfr_t x;
  mpfr_init2(x, 64);
  mpfr_set_q(x, q.backend().data(), MPFR_RNDN);
  char buf[64];
  mpfr_snprintf(buf, sizeof buf, "%.*Rg", digits, x);
  mpfr_clear(x);
  std::string s = buf;  // "3.33e-07" -> "3.33e-7"
  const auto e = s.find('e');
  if (e != std::string::npos) {
    std::size_t k = e + 1;
    if (k < s.size() && s[k] == '+') s.erase(k, 1);
    if (k < s.size() && s[k] == '-') ++k;
    while (k + 1 < s.size() && s[k] == '0') s.erase(k, 1);
  }
  return s;
}
}  // namespace

std::string three_digits(const Rational& q) { return significant_digits(q, 3); }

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
  return *v;
}

void ObserveActPomdp::resize() {
  const std::size_t N = states.size(), A = actions.size(), Z = observations.size();
  t.assign(A, std::vector<std::vector<Rational>>(N, std::vector<Rational>(N, Rational(0))));
  o.assign(A, std::vector<std::vector<Rational>>(N, std::vector<Rational>(Z, Rational(0))));
  t_at.assign(A, std::vector<Where>(N));
  o_at.assign(A, std::vector<Where>(N));
}

namespace {
// a row's sum beside its exact fraction: 12 digits, enough to show 0.999999999999
std::string approximately(const Rational& q) { return significant_digits(q, 12); }

// The largest |sum - 1| up to which a refusal suggests --rationalize; past it, --normalize (a
// tolerance that large would merge numbers that differ in their fourth decimal).
const Rational kMaxSuggestedTolerance(1, 10000);

Rational power_of_ten(long e) {
  const Integer p = boost::multiprecision::pow(Integer(10), static_cast<unsigned>(e < 0 ? -e : e));
  return e < 0 ? Rational(1) / Rational(p) : Rational(p);
}

// The smallest m * 10^e >= x with m in 1..9 (x > 0), as the text "me<e>" the options read exactly:
// the tolerance a refusal suggests, 1.3e-6 -> 2e-6.
std::string one_digit_up(const Rational& x) {
  // a guess from the digits (a double underflows below 1e-308), corrected exactly
  long e = static_cast<long>(mpz_sizeinbase(mpq_numref(x.backend().data()), 10)) -
           static_cast<long>(mpz_sizeinbase(mpq_denref(x.backend().data()), 10));
  while (power_of_ten(e) > x) --e;
  while (power_of_ten(e + 1) <= x) ++e;
  long m = 1;
  while (Rational(m) * power_of_ten(e) < x) ++m;
  if (m == 10) m = 1, ++e;
  return std::to_string(m) + "e" + std::to_string(e);
}

struct RowName {
  std::string what;                          // "the transition row T(.|s, a)"
  const std::vector<std::string>* columns;  // the entries' names
};

// What check_rows needs from the whole file before it judges one row: the option a refusal names.
struct FileFix {
  Rational worst = 0;  // the largest |sum - 1| over the rows, as the file gives them
  std::string worst_at;
  std::string text() const {
    if (worst > kMaxSuggestedTolerance)
      return "pass {normalize} to divide each row by its exact sum (no {rationalize TOL} up to 1e-4 can: a row, at " +
             worst_at + ", is " + three_digits(worst) + " from summing to 1), or correct the numbers";
    return "pass {rationalize " + one_digit_up(worst) + "}, the smallest one-digit tolerance at least every row's "
           "distance from summing to 1 (the farthest, at " + worst_at + ", is off by " + three_digits(worst) +
           "), or {normalize} to divide each row by its exact sum, or correct the numbers";
  }
};

// Rows whose simplest fractions missed 1 and took a remainder, for the report's note.
struct Completions {
  int rows = 0;
  Rational largest = 0;
  std::string largest_text;
};

void check_row(std::vector<Rational>& row, const std::string& file, const Where& at, const RowName& name,
               const ImportOptions& options, const FileFix& fix, Completions& completed, ImportReport& report) {
  const std::string place = at.text().empty() ? "the default" : at.text();
  Rational sum = 0;
  for (const auto& v : row) sum += v;
  if (sum == 0)
    throw InputError(file, at.text(), name.what + " is all zeros (or never given)" + (at.line == 0 ? " in the whole file" : ""),
                     "give the row; entries left out are 0");
  std::vector<Rational> out = row;
  Rational out_sum = sum;
  if (options.rationalize) {
    out_sum = 0;
    for (auto& v : out) out_sum += v = simplest_rational_within(v, *options.rationalize);
  }
  if (out_sum != 1) {
    const Rational off = abs(sum - 1);  // the file's row is this far from the nearest distribution (L1)
    if (options.rationalize && off <= *options.rationalize) {
      // the remainder goes to one entry: the one it moves least from the file's number, among the
      // file's nonzero entries (no new transition or observation) that stay in [0, 1]
      const Rational remainder = 1 - out_sum;
      std::size_t best = row.size();
      Rational best_move = 0;
      for (std::size_t k = 0; k < row.size(); ++k) {
        const Rational moved = out[k] + remainder;
        if (row[k] == 0 || moved < 0 || moved > 1) continue;
        const Rational move = abs(moved - row[k]);
        if (best == row.size() || move < best_move) best = k, best_move = move;
      }
      if (best == row.size())
        throw InputError(file, at.text(), name.what + ": its simplest fractions within the tolerance sum to " +
                                              out_sum.str() + ", and no entry can take the remainder and stay in [0, 1]",
                         fix.text());
      out[best] += remainder;
      ++completed.rows;
      if (abs(remainder) > completed.largest) {
        completed.largest = abs(remainder);
        completed.largest_text = three_digits(remainder) + ", to the entry '" + (*name.columns)[best] + "' of " +
                                 name.what + " (at " + place + "): " + exact_and_about(row[best]) + " in the file, " +
                                 exact_and_about(out[best]);
      }
    } else if (options.normalize) {
      for (auto& v : out) v /= out_sum;
    } else {
      const std::string out_text = out_sum.str();
      const std::string given =
          options.rationalize ? "; {rationalize " + three_digits(*options.rationalize) +
                                    "} is less than that, and its simplest fractions sum to " +
                                    (out_text.size() <= 40 ? out_text + " (about " + approximately(out_sum) + ")"
                                                           : "about " + approximately(out_sum))
                              : "";
      throw InputError(file, at.text(),
                       name.what + " sums to " + sum.str() + " (about " + approximately(sum) + "), not exactly 1: " +
                           three_digits(off) + " from 1" + given,
                       fix.text());
    }
  }
  // every change is measured from the file's own number
  for (std::size_t k = 0; k < row.size(); ++k) {
    const Rational change = abs(out[k] - row[k]);
    if (change > report.largest_change) {
      report.largest_change = change;
      report.largest_change_at = place + ": the entry '" + (*name.columns)[k] + "' of " + name.what;
    }
  }
  row = std::move(out);
}
}  // namespace

std::string exact_and_about(const Rational& q) {
  const std::string exact = q.str();
  if (exact.size() > 24)
    return "about " + three_digits(q) + " (rounded from an exact fraction of " + std::to_string(exact.size()) + " characters)";
  return exact.find('/') == std::string::npos ? exact : exact + " (about " + three_digits(q) + ")";
}

void check_rows(ObserveActPomdp& p, const ImportOptions& options, ImportReport& report) {
  const std::size_t N = p.states.size(), A = p.actions.size();
  auto t_name = [&](std::size_t a, std::size_t s) {
    return RowName{"the transition row T(.|" + p.states[s] + ", " + p.actions[a] + ")", &p.states};
  };
  auto o_name = [&](std::size_t a, std::size_t s) {
    return RowName{"the observation row O(.|" + p.actions[a] + ", " + p.states[s] + ")", &p.observations};
  };
  // the farthest row from summing to 1, for the fix a refusal names
  FileFix fix;
  auto measure = [&](const std::vector<Rational>& row, const Where& at) {
    Rational sum = 0;
    for (const auto& v : row) sum += v;
    // all-zero rows are refused on their own (no option gives them mass)
    if (sum != 0 && abs(sum - 1) > fix.worst) fix.worst = abs(sum - 1), fix.worst_at = at.text();
  };
  measure(p.start, p.start_at);
  for (std::size_t a = 0; a < A; ++a)
    for (std::size_t s = 0; s < N; ++s) measure(p.t[a][s], p.t_at[a][s]), measure(p.o[a][s], p.o_at[a][s]);
  Completions completed;
  check_row(p.start, p.file, p.start_at, RowName{"the start distribution", &p.states}, options, fix, completed, report);
  for (std::size_t a = 0; a < A; ++a)
    for (std::size_t s = 0; s < N; ++s)
      check_row(p.t[a][s], p.file, p.t_at[a][s], t_name(a, s), options, fix, completed, report);
  for (std::size_t a = 0; a < A; ++a)
    for (std::size_t s = 0; s < N; ++s)
      check_row(p.o[a][s], p.file, p.o_at[a][s], o_name(a, s), options, fix, completed, report);
  if (completed.rows > 0)
    report.notes.push_back("{rationalize " + three_digits(*options.rationalize) + "}: in " + std::to_string(completed.rows) +
                           (completed.rows == 1 ? " row" : " rows") +
                           " the simplest fractions did not sum to 1 (the file's rows are within the tolerance of "
                           "summing to 1): each such row's remainder went to the one entry it moves least; the largest "
                           "remainder, " + completed.largest_text);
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

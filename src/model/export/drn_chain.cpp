#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <sstream>
#include <tuple>
#include <cctype>

#include "apx/common/error.hpp"
#include "apx/model/export.hpp"

namespace apx {

namespace {
// A label Storm reads as one word: letters, digits and '_' only; every other character
// becomes '_' (tiger-left: obs_0_tiger_left).
std::string label_word(const std::string& s) {
  std::string out;
  for (char c : s) out += std::isalnum(static_cast<unsigned char>(c)) ? c : '_';
  return out;
}
// The mapping loses characters, so a label names one observation only while no two names give
// the same word (tiger-left and tiger_left would both read tiger_left): refused otherwise.
void check_label_words(const Model& m) {
  std::map<std::string, int> first;
  for (int o = 0; o < m.n_obs(); ++o) {
    auto [it, fresh] = first.emplace(label_word(m.observations[o]), o);
    if (!fresh)
      throw InputError(m.file, "/observations",
                       "observations \"" + escape_braces(m.observations[it->second]) + "\" and \"" +
                           escape_braces(m.observations[o]) + "\" both give the DRN label word " + it->first +
                           " (a label keeps letters, digits and '_'; every other character becomes '_')",
                       "rename one of them in the model");
  }
}
std::string double_text(double x) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", x);
  return buf;
}
}  // namespace

namespace {
// pi(a | q) in doubles: the softmax of a logits policy, its largest logit subtracted first.
std::vector<std::vector<double>> softmax_doubles(const Policy& p) {
  std::vector<std::vector<double>> pi;
  const int A = p.n_actions;
  for (int q = 0; q < p.n_memory(); ++q) {
    double hi = -1e300;
    for (int a = 0; a < A; ++a) hi = std::max(hi, p.values[q][a].convert_to<double>());
    std::vector<double> row(static_cast<std::size_t>(A));
    double sum = 0;
    for (int a = 0; a < A; ++a) sum += row[a] = std::exp(p.values[q][a].convert_to<double>() - hi);
    for (auto& x : row) x /= sum;
    pi.push_back(row);
  }
  return pi;
}

// The product of model and policy up to the horizon: states (t, q, s, o + 1) (o + 1 = 0 is
// "none"), numbered from 1 in breadth-first order (0 is the root), and each one's row.
struct ProductChain {
  using Key = std::tuple<int, int, int, int>;
  struct Row {
    std::map<std::uint64_t, Rational> exact;
    std::map<std::uint64_t, double> approx;
  };
  std::map<Key, std::uint64_t> index;
  std::vector<Key> keys;
  std::vector<Row> rows;
  Row root;

  std::uint64_t state_of(const Key& k, const DrnExportOptions& options) {
    auto [it, fresh] = index.emplace(k, keys.size() + 1);  // 0 is the root
    if (fresh) {
      if (keys.size() + 1 >= options.max_states)
        throw WorkRefused("the product of model and policy has more than " + std::to_string(options.max_states) +
                          " states by step " + std::to_string(std::get<0>(k)) + " (of " + std::to_string(options.horizon + 1) +
                          "); horizon " + std::to_string(std::max(0, std::get<0>(k) - 2)) + " fits, or raise {max_states}");
      keys.push_back(k);
      rows.emplace_back();
    }
    return it->second;
  }
};

ProductChain build_product(const Model& m, const Policy& p, const DrnExportOptions& options, bool exact) {
  const int N = m.n_states(), O = m.n_obs(), A = m.n_actions(), T = options.horizon;
  std::vector<std::vector<Rational>> pi_q;
  std::vector<std::vector<double>> pi_d;
  if (exact)
    pi_q = p.rational_probabilities();
  else
    pi_d = softmax_doubles(p);
  ProductChain c;
  for (int s = 0; s < N; ++s)
    if (m.initial[s] != 0) {
      const std::uint64_t k = c.state_of(ProductChain::Key{0, 0, s, 0}, options);
      c.root.exact[k] = m.initial[s];
      c.root.approx[k] = m.initial[s].convert_to<double>();
    }
  // breadth first: keys grow while the loop runs, layer by layer (t increases with the index)
  for (std::size_t i = 0; i < c.keys.size(); ++i) {
    const auto [t, q, s, last] = c.keys[i];
    if (t == T + 1) continue;  // absorbing, written below
    const int state = s;  // a lambda cannot capture a structured binding before C++20 (clang)
    const auto& P_of = [&](int a) -> const std::vector<Rational>& { return m.transition_of(a)[state]; };
    for (int a = 0; a < A; ++a) {
      const bool zero = exact ? pi_q[q][a] == 0 : pi_d[q][a] == 0;
      if (zero) continue;
      for (int o = 0; o < O; ++o) {
        if (m.emission[s][a][o] == 0) continue;
        const int q2 = p.next[q][o];
        for (int u = 0; u < N; ++u) {
          const Rational& tr = P_of(a)[u];
          if (tr == 0) continue;
          const std::uint64_t k = c.state_of(ProductChain::Key{t + 1, q2, u, o + 1}, options);
          if (exact)
            c.rows[i].exact[k] += pi_q[q][a] * m.emission[s][a][o] * tr;
          else
            c.rows[i].approx[k] += pi_d[q][a] * (m.emission[s][a][o] * tr).convert_to<double>();
        }
      }
    }
  }
  return c;
}
}  // namespace

std::string export_drn(const Model& m, const Policy& p, const DrnExportOptions& options, DrnExportSummary& summary) {
  const int T = options.horizon;
  check_label_words(m);
  summary.exact = p.has_rational_probabilities();
  const ProductChain c = build_product(m, p, options, summary.exact);
  summary.states = c.keys.size() + 1;
  std::ostringstream out;
  out << "// apx export drn: the product of model " << (m.name.empty() ? m.file : m.name) << " and a memory-" << p.memory
      << " policy up to horizon " << T << " (states (step, memory, state, last observation))\n"
      << "@type: DTMC\n@value_type: " << (summary.exact ? "rational" : "double") << "\n@parameters\n\n@reward_models\n\n"
      << "@nr_states\n" << summary.states << "\n@nr_choices\n" << summary.states << "\n@model\n";
  auto write_row = [&](const ProductChain::Row& r) {
    if (summary.exact) {
      for (const auto& [k, v] : r.exact) out << "\t\t" << k << " : " << v.str() << "\n", ++summary.transitions;
    } else {
      for (const auto& [k, v] : r.approx) out << "\t\t" << k << " : " << double_text(v) << "\n", ++summary.transitions;
    }
  };
  out << "state 0 init\n\taction 0\n";
  write_row(c.root);
  for (std::size_t i = 0; i < c.keys.size(); ++i) {
    const auto [t, q, s, last] = c.keys[i];
    // a comment at column 0 (Storm skips lines that begin with //) says what the state is
    out << "// state " << i + 1 << ": t=" << t << " memory " << p.history_label(q, m) << " state " << m.states[s] << "\n";
    out << "state " << i + 1 << " step_" << t;
    if (last > 0) out << " obs_" << last - 1 << "_" << label_word(m.observations[last - 1]);
    if (t == T + 1) out << " done";
    out << "\n\taction 0\n";
    if (t == T + 1) {
      out << "\t\t" << i + 1 << " : 1\n";
      ++summary.transitions;
    } else {
      write_row(c.rows[i]);
    }
  }
  return out.str();
}

}  // namespace apx

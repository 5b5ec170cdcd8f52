// Exact counts and tables of the enumeration, without running it: the work estimate from the
// zero pattern, P(o | a) of one sequence, and the posterior table.
#include <functional>
#include <map>

#include "apx/engine/engine.hpp"
#include "apx/common/error.hpp"
#include "../enumeration/enumeration_count.hpp"

namespace apx {

namespace engine {
std::string count_str(Count c) {
  if (c == 0) return "0";
  std::string s;
  while (c > 0) {
    s += static_cast<char>('0' + static_cast<int>(c % 10));
    c /= 10;
  }
  return std::string(s.rbegin(), s.rend());
}
}  // namespace engine

WorkEstimate estimate_work(const Model& m, const Policy& p, int horizon, double cap) {
  const int N = m.n_states(), S = static_cast<int>(m.initial_support.size());
  std::vector<std::vector<bool>> allowed(p.n_memory(), std::vector<bool>(m.n_actions(), true));
  if (p.param == Parameterization::Probabilities)
    for (int q = 0; q < p.n_memory(); ++q)
      for (int a = 0; a < m.n_actions(); ++a) allowed[q][a] = p.values[q][a] != 0;
  // Zero pattern propagation: P(y) > 0 exactly when the supports say so (all terms >= 0).
  using Key = std::pair<int, std::vector<bool>>;
  std::map<Key, long double> cur;
  std::vector<bool> sup(static_cast<std::size_t>(S) * N, false);
  for (int k = 0; k < S; ++k) sup[k * N + m.initial_support[k]] = true;
  cur[{0, sup}] = 1;
  WorkEstimate w;
  w.sequences_per_depth.push_back(1);
  long double crude_factor = 1;
  for (int depth = 0; depth <= horizon; ++depth) {
    std::map<Key, long double> next;
    long double total = 0;
    for (const auto& [key, count] : cur)
      for (int a = 0; a < m.n_actions(); ++a) {
        if (!allowed[key.first][a]) continue;
        for (int o = 0; o < m.n_obs(); ++o) {
          std::vector<bool> s2(sup.size(), false);
          bool any = false;
          for (int k = 0; k < S; ++k)
            for (int j = 0; j < N; ++j) {
              if (!key.second[k * N + j] || m.emission[j][a][o] == 0) continue;
              if (depth == horizon) {
                any = true;
                continue;
              }
              for (int i = 0; i < N; ++i)
                if (m.transition_of(a)[j][i] != 0) s2[k * N + i] = true, any = true;
            }
          if (!any) continue;
          total += count;
          if (depth < horizon) next[{p.next[key.first][o], s2}] += count;
        }
      }
    w.sequences_per_depth.push_back(total);
    if ((next.size() > cap || total > 1e30L) && depth < horizon) {
      // Too many patterns to finish exactly: bound the rest by full branching.
      w.exact = false;
      crude_factor = static_cast<long double>(m.n_actions()) * m.n_obs();
      long double t = total;
      for (int d = depth + 1; d <= horizon; ++d) {
        t *= crude_factor;
        w.sequences_per_depth.push_back(t);
      }
      break;
    }
    cur.swap(next);
  }
  for (std::size_t d = 0; d + 1 < w.sequences_per_depth.size(); ++d) w.tree_nodes += w.sequences_per_depth[d];
  return w;
}
Rational sequence_probability(const Model& m, const std::vector<int>& actions, const std::vector<int>& observations,
                              int s0) {
  if (actions.size() != observations.size() || actions.empty())
    throw InputError("", "", "a sequence needs as many actions as observations, at least one");
  const int N = m.n_states();
  std::vector<Rational> alpha(N);
  if (s0 >= 0)
    alpha[s0] = 1;
  else
    alpha = m.initial;
  for (std::size_t t = 0; t < actions.size(); ++t) {
    std::vector<Rational> next(N);
    for (int j = 0; j < N; ++j) {
      if (alpha[j] == 0) continue;
      Rational w = alpha[j] * m.emission[j][actions[t]][observations[t]];
      if (w == 0) continue;
      for (int i = 0; i < N; ++i) next[i] += w * m.transition_of(actions[t])[j][i];
    }
    alpha.swap(next);
  }
  Rational sum = 0;
  for (const auto& x : alpha) sum += x;
  return sum;
}

std::vector<PosteriorRow> posterior_table(const Model& m, const Policy& p, int horizon, std::size_t limit) {
  if (!p.has_rational_probabilities())
    throw InputError(p.file, "/parameterization", "the exact posterior table needs rational policy probabilities",
                     "give the policy as probabilities, or drop {posterior}");
  auto pi = p.rational_probabilities();
  const int N = m.n_states(), S = static_cast<int>(m.initial_support.size());
  std::vector<PosteriorRow> rows;
  // Depth-first over (a_t, o_t); alpha[k][s] = P(s0_k, o_{0:t-1}, s_t | a_{0:t-1}), w = policy weight.
  std::function<void(int, int, const std::vector<Rational>&, const Rational&, PosteriorRow&)> go =
      [&](int t, int q, const std::vector<Rational>& alpha, const Rational& w, PosteriorRow& path) {
        for (int a = 0; a < m.n_actions(); ++a) {
          if (pi[q][a] == 0) continue;
          for (int o = 0; o < m.n_obs(); ++o) {
            std::vector<Rational> next(alpha.size());
            std::vector<Rational> f(S);
            bool any = false;
            for (int k = 0; k < S; ++k)
              for (int j = 0; j < N; ++j) {
                Rational x = alpha[k * N + j] * m.emission[j][a][o];
                if (x == 0) continue;
                any = true;
                f[k] += x;
                for (int i = 0; i < N; ++i) next[k * N + i] += x * m.transition_of(a)[j][i];
              }
            if (!any) continue;
            path.actions.push_back(a);
            path.observations.push_back(o);
            Rational w2 = w * pi[q][a];
            if (t == horizon) {
              if (rows.size() >= limit)
                throw WorkRefused("the posterior table has more than " + std::to_string(limit) +
                                  " rows; lower the horizon or raise {max_rows}");
              PosteriorRow r = path;
              Rational fy = 0;
              for (const auto& x : f) fy += x;
              r.probability = w2 * fy;
              for (const auto& x : f) r.posterior.push_back(x / fy);
              rows.push_back(std::move(r));
            } else {
              go(t + 1, p.next[q][o], next, w2, path);
            }
            path.actions.pop_back();
            path.observations.pop_back();
          }
        }
      };
  std::vector<Rational> alpha(static_cast<std::size_t>(S) * N);
  for (int k = 0; k < S; ++k) alpha[k * N + m.initial_support[k]] = m.initial[m.initial_support[k]];
  PosteriorRow path;
  go(0, 0, alpha, Rational(1), path);
  return rows;
}

}  // namespace apx

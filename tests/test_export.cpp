// apx export drn: the chain's rows are distributions, and its layers carry apx's process: the
// mass at step t on states labelled obs_k is P(o_{t-1} = k), summed over state paths.
#include <catch2/catch.hpp>
#include <algorithm>
#include <map>
#include <sstream>

#include "apx/claims/claims.hpp"
#include "apx/common/error.hpp"
#include "apx/model/export.hpp"
#include "apx/claims/random_model.hpp"
#include "helpers.hpp"

using namespace apx;

namespace {
struct Chain {
  std::map<long, std::vector<std::string>> labels;
  std::map<long, std::vector<std::pair<long, Rational>>> rows;
  std::string value_type;
};
Chain read_chain(const std::string& text) {
  Chain c;
  std::istringstream in(text);
  long state = -1;
  for (std::string line; std::getline(in, line);) {
    if (line.rfind("//", 0) == 0 || line.empty()) continue;
    std::istringstream w(line);
    std::string first;
    w >> first;
    if (first == "@value_type:") w >> c.value_type;
    if (first == "state") {
      w >> state;
      for (std::string l; w >> l;) c.labels[state].push_back(l);
    } else if (state >= 0 && first != "action") {
      long target = std::stol(first);
      std::string colon, value;
      w >> colon >> value;
      c.rows[state].emplace_back(target, *parse_rational(value));
    }
  }
  return c;
}
}  // namespace

TEST_CASE("export drn: exact distributions whose layers are apx's process", "[export]") {
  for (std::uint64_t seed = 1; seed <= 24; ++seed) {
    RandomModelSpec spec{1 + static_cast<int>(seed % 3), 1 + static_cast<int>((seed / 3) % 3), 1 + static_cast<int>((seed / 9) % 2) + 1, 0.3, 6};
    spec.action_dependent = seed % 2 == 0;
    Model m = random_model(seed, spec);
    Policy p = random_policy(seed, m, static_cast<int>(seed % 3), false);
    const int T = static_cast<int>(seed % 3);
    DrnExportSummary summary;
    const std::string text = export_drn(m, p, DrnExportOptions{T}, summary);
    INFO("seed " << seed << "\n" << text);
    REQUIRE(summary.exact);
    Chain c = read_chain(text);
    CHECK(c.value_type == "rational");
    CHECK(c.rows.size() == summary.states);
    for (const auto& [s, row] : c.rows) {
      Rational sum = 0;
      for (const auto& [u, v] : row) {
        sum += v;
        CHECK(c.rows.count(u) == 1);
      }
      CHECK(sum == 1);
    }
    // forward: the mass on each state, layer by layer (the chain is acyclic but for the last layer)
    std::map<long, Rational> mass;  // layer 0: the root's row
    for (const auto& [u, x] : c.rows[0]) mass[u] += x;
    CHECK(std::find(c.labels[0].begin(), c.labels[0].end(), "init") != c.labels[0].end());
    for (int t = 0; t <= T + 1; ++t) {
      std::map<long, Rational> next;
      std::map<int, Rational> by_obs;
      for (const auto& [s, v] : mass) {
        for (const auto& l : c.labels[s])
          if (l.rfind("obs_", 0) == 0) by_obs[std::stoi(l.substr(4))] += v;
        if (t <= T)
          for (const auto& [u, x] : c.rows[s]) next[u] += v * x;
      }
      if (t >= 1) {  // P(o_{t-1} = k) from sums over state paths of the whole process
        std::map<int, Rational> ref;
        for (const Sequence& y : all_sequences(m, t - 1)) {
          Rational py = joint_by_paths(m, p, y);
          if (py != 0) ref[y.observations.back()] += py;
        }
        CHECK(by_obs == ref);
      }
      if (t <= T) mass.swap(next);
    }
  }
}

TEST_CASE("export drn: a logit policy's chain is in doubles; a product too large is refused", "[export]") {
  Model m = random_model(3, RandomModelSpec{3, 2, 2, 0.2, 6});
  Policy p = random_policy(3, m, 1, true);
  DrnExportSummary summary;
  const std::string text = export_drn(m, p, DrnExportOptions{2}, summary);
  CHECK_FALSE(summary.exact);
  CHECK(text.find("@value_type: double") != std::string::npos);
  CHECK_THROWS_AS(export_drn(m, p, DrnExportOptions{6, 20}, summary), WorkRefused);
}

TEST_CASE("export drn: a label is obs_<k>_<name> with '_' for '-'; names that would share a label are refused", "[export]") {
  Model m = load_model(test::model_path("tiger.json"));
  Policy p = load_policy(test::model_path("tiger-policy.json"), m);
  DrnExportSummary summary;
  Chain c = read_chain(export_drn(m, p, DrnExportOptions{1}, summary));
  std::map<std::string, int> seen;
  for (const auto& [s, labels] : c.labels)
    for (const auto& l : labels) ++seen[l];
  CHECK(seen.count("obs_0_tiger_left") == 1);  // the observation "tiger-left"
  CHECK(seen.count("obs_1_tiger_right") == 1);
  CHECK(seen.count("obs_2_none") == 1);
  // "tiger_left" beside "tiger-left": both would read tiger_left, so the label would not say which
  m.observations[1] = "tiger_left";
  CHECK_THROWS_AS(export_drn(m, p, DrnExportOptions{1}, summary), InputError);
  CHECK_THROWS_WITH(export_drn(m, p, DrnExportOptions{1}, summary),
                    Catch::Contains("\"tiger-left\" and \"tiger_left\" both give the DRN label word tiger_left") &&
                        Catch::Contains("rename one"));
}

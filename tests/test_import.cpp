// The importers: random Cassandra and DRN files, written in every form of their grammars,
// against a direct implementation of each file's own semantics (act, move, observe the new
// state); the real published files; rationalize and normalize; malformed files.
#include <catch2/catch.hpp>
#include <mpfi.h>
#include <mpfr.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <functional>
#include <map>
#include <optional>
#include <random>
#include <sstream>
#include <tuple>
#include <type_traits>

#include <nlohmann/json.hpp>

#include "apx/common/error.hpp"
#include "apx/model/importers.hpp"
#include "helpers.hpp"

using namespace apx;
using namespace apx::test;

namespace {
// A POMDP in the files' timing, with probabilities that are exact decimals (multiples of 1/8
// or 1/5), as the generator and the direct semantics see it.
struct FilePomdp {
  int N = 0, A = 0, Z = 0;
  std::vector<Rational> start;
  std::vector<std::vector<std::vector<Rational>>> t, o;  // t[a][s][s'], o[a][s'][z]
  std::vector<int> drn_obs;                            // DRN: the observation of each state
};

std::string dec(const Rational& q) {  // exact decimal of a multiple of 1/8 or 1/5 (denominator 2^a 5^b)
  std::ostringstream s;
  s.precision(6);
  s << std::fixed << q.convert_to<double>();
  return s.str();
}

std::vector<Rational> random_row(std::mt19937_64& rng, int n) {
  const int den = rng() % 2 ? 8 : 5;
  std::vector<int> k(static_cast<std::size_t>(n), 0);
  for (int i = 0; i < den; ++i) ++k[rng() % static_cast<unsigned>(n)];
  std::vector<Rational> row;
  for (int x : k) row.push_back(Rational(x, den));
  return row;
}

FilePomdp random_pomdp(std::mt19937_64& rng, bool drn) {
  FilePomdp f;
  f.N = 1 + static_cast<int>(rng() % 3);
  f.A = 1 + static_cast<int>(rng() % 3);
  f.Z = 1 + static_cast<int>(rng() % 3);
  f.start = random_row(rng, f.N);
  f.t.resize(f.A);
  f.o.resize(f.A);
  for (int a = 0; a < f.A; ++a)
    for (int s = 0; s < f.N; ++s) f.t[a].push_back(random_row(rng, f.N));
  if (drn) {
    for (int s = 0; s < f.N; ++s) f.drn_obs.push_back(static_cast<int>(rng() % static_cast<unsigned>(f.Z)));
    for (int a = 0; a < f.A; ++a) {
      f.o[a].assign(f.N, std::vector<Rational>(f.Z, Rational(0)));
      for (int s = 0; s < f.N; ++s) f.o[a][s][f.drn_obs[s]] = 1;
    }
  } else {
    for (int a = 0; a < f.A; ++a)
      for (int s = 0; s < f.N; ++s) f.o[a].push_back(random_row(rng, f.Z));
  }
  return f;
}

// The file in a random mix of the grammar's forms: names or numbers; start as a vector,
// uniform or include/exclude lists where they say the same; T and O per action in matrix, row or
// entry form, entries over a `*` wildcard background that later lines override.
std::string cassandra_text(const FilePomdp& f, std::mt19937_64& rng) {
  const bool named = rng() % 2;
  auto state = [&](int s) { return named ? "s" + std::to_string(s) : std::to_string(s); };
  auto action = [&](int a) { return named ? "act" + std::to_string(a) : std::to_string(a); };
  auto obs = [&](int z) { return named ? "z" + std::to_string(z) : std::to_string(z); };
  std::ostringstream out;
  out << "# a random file\ndiscount: 0.95\nvalues: reward\n";
  auto list = [&](const char* kw, int n, const std::function<std::string(int)>& name) {
    out << kw << ":";
    if (named) {
      for (int k = 0; k < n; ++k) out << " " << name(k);
    } else {
      out << " " << n;
    }
    out << "\n";
  };
  list("states", f.N, state);
  list("actions", f.A, action);
  list("observations", f.Z, obs);
  bool uniform = true;
  for (const auto& v : f.start) uniform = uniform && v == f.start[0];
  if (uniform && rng() % 2) {
    out << "start: uniform\n";
  } else {
    out << "start:";
    for (const auto& v : f.start) out << " " << dec(v);
    out << "\n";
  }
  auto section = [&](const char* kw, const std::vector<std::vector<std::vector<Rational>>>& m, int cols,
                     const std::function<std::string(int)>& col) {
    for (int a = 0; a < f.A; ++a) {
      switch (rng() % 3) {
        case 0:  // matrix
          out << kw << ": " << action(a) << "\n";
          for (int s = 0; s < f.N; ++s) {
            for (int c = 0; c < cols; ++c) out << dec(m[a][s][c]) << " ";
            out << "\n";
          }
          break;
        case 1:  // rows
          for (int s = 0; s < f.N; ++s) {
            out << kw << ": " << action(a) << " : " << state(s) << "\n";
            for (int c = 0; c < cols; ++c) out << dec(m[a][s][c]) << " ";
            out << "\n";
          }
          break;
        default:  // entries over a wildcard background written first, and a wrong value overridden
          out << kw << ": " << action(a) << " : * : * 0.0\n";
          for (int s = 0; s < f.N; ++s)
            for (int c = 0; c < cols; ++c)
              if (m[a][s][c] != 0 || rng() % 3 == 0) {
                if (rng() % 2) out << kw << ": " << action(a) << " : " << state(s) << " : " << col(c) << " 0.5\n";
                out << kw << ": " << action(a) << " : " << state(s) << " : " << col(c) << (rng() % 2 ? " : " : " ")
                    << dec(m[a][s][c]) << "\n";
              }
      }
    }
  };
  out << "\n";
  section("T", f.t, f.N, state);
  section("O", f.o, f.Z, obs);
  out << "R: * : * : * : * 1.0\n";
  return out.str();
}

std::string drn_text(const FilePomdp& f, std::mt19937_64& rng, bool spread) {
  std::ostringstream out;
  out << "// random\n@type: POMDP\n@value_type: double\n@parameters\n\n@reward_models\n\n@nr_states\n"
      << f.N + (spread ? 1 : 0) << "\n@nr_choices\n" << f.N * f.A + (spread ? 1 : 0) << "\n@model\n";
  const int shift = spread ? 1 : 0;
  std::vector<std::string> names;
  for (int a = 0; a < f.A; ++a) names.push_back(rng() % 2 ? "go" + std::to_string(a) : std::to_string(a));
  if (names.size() > 1 && names[0] == names[1]) names[1] += "x";
  if (spread) {
    out << "state 0 {" << f.Z << "} [0] init\n\taction init [0]\n";
    for (int s = 0; s < f.N; ++s)
      if (f.start[s] != 0) out << "\t\t" << s + 1 << " : " << dec(f.start[s]) << "\n";
  }
  for (int s = 0; s < f.N; ++s) {
    out << "state " << s + shift << " {" << f.drn_obs[s] << "} [0]" << (!spread && s == 0 ? " init" : "") << "\n";
    for (int a = 0; a < f.A; ++a) {
      out << "\taction " << names[a] << " [1.5]\n";
      for (int u = 0; u < f.N; ++u)
        if (f.t[a][s][u] != 0) out << "\t\t" << u + shift << " : " << dec(f.t[a][s][u]) << "\n";
    }
  }
  return out.str();
}

// The files' own semantics, directly: P(s0, a_0, z_1, ..., a_{T-1}, z_T) (Cassandra: z_{t+1} ~
// O(.|a_t, s_{t+1})), or with z_0 = obs(s_0) first (DRN), under mu(a | last K observations).
using Joint = std::map<std::vector<int>, std::vector<Rational>>;  // (a, z interleaved) -> by s0
void direct(const FilePomdp& f, bool drn, int K, const std::function<Rational(const std::vector<int>&, int)>& mu, int T,
            Joint& out) {
  struct Node {
    int s0, s;
    Rational p;
    std::vector<int> y, z;
  };
  std::vector<Node> level;
  for (int s = 0; s < f.N; ++s) {
    if (f.start[s] == 0) continue;
    Node n{s, s, f.start[s], {}, {}};
    if (drn) n.y.push_back(f.drn_obs[s]), n.z.push_back(f.drn_obs[s]);
    level.push_back(n);
  }
  for (int t = 0; t < T; ++t) {
    std::vector<Node> next;
    for (const auto& n : level)
      for (int a = 0; a < f.A; ++a) {
        std::vector<int> mem(n.z.end() - std::min<long>(K, static_cast<long>(n.z.size())), n.z.end());
        const Rational pa = mu(mem, a);
        if (pa == 0) continue;
        for (int u = 0; u < f.N; ++u)
          for (int z = 0; z < f.Z; ++z) {
            const Rational p = n.p * pa * f.t[a][n.s][u] * f.o[a][u][z];
            if (p == 0) continue;
            Node m{n.s0, u, p, n.y, n.z};
            m.y.push_back(a);
            m.y.push_back(z);
            m.z.push_back(z);
            next.push_back(m);
          }
      }
    level.swap(next);
  }
  for (const auto& n : level) {
    auto& v = out[n.y];
    v.resize(static_cast<std::size_t>(f.N), Rational(0));
    v[static_cast<std::size_t>(n.s0)] += n.p;
  }
}

double entropy_bits(const Joint& j) {
  double h = 0;
  for (const auto& [y, v] : j) {
    Rational py = 0;
    for (const auto& x : v) py += x;
    for (const auto& x : v)
      if (x != 0) h -= x.convert_to<double>() * std::log2((x / py).convert_to<double>());
  }
  return h;
}

// A rational-probability policy over the last K file observations, and apx's policy for the
// imported model: memory 2K, the file's rows at act steps, arbitrary rows at observe steps.
struct Policies {
  std::map<std::vector<int>, std::vector<Rational>> rows;  // file history -> mu(.|history)
  Policy apx;
};
Policies random_policies(std::mt19937_64& rng, const FilePomdp& f, const Model& m, int K, bool drn) {
  Policies p;
  p.apx = empty_policy(m, 2 * K);
  p.apx.param = Parameterization::Probabilities;
  const int dummy = m.n_obs() - 1;
  for (int q = 0; q < p.apx.n_memory(); ++q) {
    const auto& h = p.apx.histories[q];
    // K = 0: the one row serves both steps
    const bool act = K == 0 || (drn ? (!h.empty() && h.back() != dummy) : (h.empty() || h.back() != dummy));
    std::vector<int> zs;
    for (int o : h)
      if (o != dummy) zs.push_back(o);
    if (static_cast<int>(zs.size()) > K) zs.erase(zs.begin(), zs.end() - K);
    // the apx history's own observations name the file's (the imported names are the file's)
    std::vector<int> file_h;  // DRN names observations by the file's numbers, and keeps only those used
    for (int o : zs) file_h.push_back(drn ? std::stoi(m.observations[o]) : o);
    if (act) {
      if (!p.rows.count(file_h)) {
        auto r = random_row(rng, f.A);
        if (rng() % 4 == 0) std::fill(r.begin(), r.end(), Rational(0)), r[rng() % static_cast<unsigned>(f.A)] = 1;
        p.rows[file_h] = r;
      }
      p.apx.values.push_back(p.rows[file_h]);
    } else {
      p.apx.values.push_back(random_row(rng, f.A));  // changes nothing: the observe step ignores the action
    }
  }
  return p;
}

Model write_and_import(const std::string& text, bool drn, const ImportOptions& options = {}) {
  ImportReport report;
  return drn ? import_drn_text(text, "random", options, report) : import_cassandra_text(text, "random", options, report);
}

// The imported observation index of the file's observation z: the importer keeps the file's order.
void check_against_direct(bool drn, std::uint64_t seed, int* naive_differs = nullptr) {
  std::mt19937_64 rng(seed);
  FilePomdp f = random_pomdp(rng, drn);
  const bool spread = drn && rng() % 2;
  if (drn && !spread) {  // one init state: the start is a point mass
    std::fill(f.start.begin(), f.start.end(), Rational(0));
    f.start[0] = 1;
  }
  const std::string text = drn ? drn_text(f, rng, spread) : cassandra_text(f, rng);
  INFO("seed " << seed << "\n" << text);
  Model m = write_and_import(text, drn);
  if (!drn) REQUIRE(m.n_obs() == f.Z + 1);
  auto apx_obs = [&](int z) { return drn ? m.index_of_observation(std::to_string(z)) : z; };
  const bool control = !drn && naive_differs != nullptr;
  for (int K : {0, 1}) {
    Policies pol = random_policies(rng, f, m, K, drn);
    for (int T = 0; T <= 2; ++T) {
      if (!drn && T == 0) continue;  // Cassandra's first observation comes after the first move
      Joint j;
      direct(f, drn, K, [&](const std::vector<int>& h, int a) { return pol.rows.at(h)[static_cast<std::size_t>(a)]; }, T, j);
      const int apx_horizon = drn ? 2 * T : 2 * T - 1;
      EngineResult r = evaluate(m, pol.apx, options(apx_horizon, Arithmetic::Exact, Mode::Tree));
      const double h = entropy_bits(j);
      INFO("K=" << K << " T=" << T << " direct H=" << h << " apx [" << r.entropy.lower << ", " << r.entropy.upper << "]");
      CHECK(std::abs(h - 0.5 * (lower_q(r.entropy) + upper_q(r.entropy)).convert_to<double>()) < 1e-9);
      if (control && T >= 1) {
        // the control: the file read in apx's own timing, one apx step per file step
        // (o_t ~ O(.|a_t, s_t), then s_{t+1} ~ T(.|s_t, a_t)), horizon T - 1
        Model naive;
        for (int s = 0; s < f.N; ++s) naive.states.push_back("s" + std::to_string(s));
        for (int z = 0; z < f.Z; ++z) naive.observations.push_back(m.observations[z]);
        naive.actions = m.actions;
        naive.initial = f.start;
        naive.transition_by_action = f.t;
        naive.emission.assign(f.N, std::vector<std::vector<Rational>>(f.A));
        for (int s = 0; s < f.N; ++s)
          for (int a = 0; a < f.A; ++a) naive.emission[s][a] = f.o[a][s];
        naive = model_from_json(model_to_json(naive), "naive");
        Policy np = empty_policy(naive, K);
        np.param = Parameterization::Probabilities;
        for (const auto& hist : np.histories) np.values.push_back(pol.rows.at(hist));
        EngineResult rn = evaluate(naive, np, options(T - 1, Arithmetic::Exact, Mode::Tree));
        if (std::abs(h - lower_q(rn.entropy).convert_to<double>()) > 1e-6) ++*naive_differs;
      }
    }
  }
  // open loop, exactly: P(file observations | file actions) is apx's P(o | a) with the dummy at
  // act steps and any action at observe steps
  for (int T = 1; T <= 2; ++T) {
    Joint uniform;
    direct(f, drn, 0, [&](const std::vector<int>&, int) { return Rational(1); }, T, uniform);
    for (const auto& [y, by_s0] : uniform) {
      Rational file_p = 0;
      for (const auto& x : by_s0) file_p += x;
      std::vector<int> as, os;
      std::size_t k = 0;
      const int dummy = m.n_obs() - 1;
      if (drn) as.push_back(static_cast<int>(rng() % static_cast<unsigned>(f.A))), os.push_back(apx_obs(y[k++]));
      for (; k < y.size(); k += 2) {
        as.push_back(y[k]), os.push_back(dummy);                                                        // act step
        as.push_back(static_cast<int>(rng() % static_cast<unsigned>(f.A))), os.push_back(apx_obs(y[k + 1]));  // observe step
      }
      CHECK(sequence_probability(m, as, os) == file_p);
    }
  }
}
}  // namespace

TEST_CASE("Cassandra files: the imported model is the file's process (random files in every form)", "[import]") {
  int naive_differs = 0;
  for (std::uint64_t seed = 1; seed <= 40; ++seed) check_against_direct(false, seed, &naive_differs);
  // the same check fails the mapping that keeps apx's timing: the comparison can tell them apart
  CHECK(naive_differs >= 10);
}

TEST_CASE("DRN files: the imported model is the file's process (random files, spread and point starts)", "[import]") {
  for (std::uint64_t seed = 101; seed <= 130; ++seed) check_against_direct(true, seed);
}

TEST_CASE("simplest rationals within a tolerance", "[import]") {
  CHECK(simplest_rational_within(*parse_rational("0.15000000000000002"), Rational(1, 1000000000)) == Rational(3, 20));
  CHECK(simplest_rational_within(*parse_rational("0.333333"), Rational(1, 100000)) == Rational(1, 3));
  CHECK(simplest_rational_within(*parse_rational("0.07692307692"), Rational(1, 1000000000)) == Rational(1, 13));
  CHECK(simplest_rational_within(*parse_rational("0.333333"), Rational(0)) == Rational(333333, 1000000));
  CHECK(simplest_rational_within(*parse_rational("0.5"), Rational(1, 10)) == Rational(1, 2));
  CHECK(simplest_rational_within(*parse_rational("2.5"), Rational(1, 10)) == Rational(5, 2));
  CHECK(simplest_rational_within(*parse_rational("0.0000001"), Rational(1, 1000000)) == Rational(0));
  // against a search over denominators: the smallest q with a p/q in [x - tol, x + tol]
  std::mt19937_64 rng(5);
  for (int i = 0; i < 300; ++i) {
    const Rational x(static_cast<long>(rng() % 100000), 100000), tol(1, static_cast<long>(1 + rng() % 5000));
    const Rational r = simplest_rational_within(x, tol);
    CHECK(abs(r - x) <= tol);
    const long q = boost::multiprecision::denominator(r).convert_to<long>();
    for (long d = 1; d < q; ++d) {
      // no fraction with a smaller denominator in the interval
      const Rational lo = (x - tol) * d, hi = (x + tol) * d;
      const boost::multiprecision::mpz_int c = boost::multiprecision::numerator(lo) / boost::multiprecision::denominator(lo);
      bool found = false;
      for (boost::multiprecision::mpz_int k = c - 1; k <= c + 2; ++k)
        if (Rational(k) >= lo && Rational(k) <= hi && k >= 0) found = true;
      CHECK_FALSE(found);
    }
  }
}

TEST_CASE("the published files: import exactly, with --rationalize, with --normalize, or a clear error", "[import]") {
  auto import = [](const std::string& name, const ImportOptions& o, bool drn = false) {
    ImportReport r;
    Model m = drn ? import_drn(shared_path("data/pomdp/" + name), o, r) : import_cassandra(shared_path("data/pomdp/" + name), o, r);
    return std::make_pair(m, r);
  };
  auto fails = [](const std::function<void()>& f, const std::string& needle) {
    try {
      f();
    } catch (const InputError& e) {
      INFO(e.what());
      CHECK(std::string(e.what()).find(needle) != std::string::npos);
      return;
    }
    FAIL("no error; expected one with " << needle);
  };
  const ImportOptions exact{}, rational{Rational(1, 1000000000), false}, normal{std::nullopt, true};
  // concert's decimals are the intended fractions: exact, nothing changed
  auto [concert, rc] = import("concert.POMDP", exact);
  CHECK(rc.largest_change == 0);
  CHECK(concert.n_states() == 2 + 2 * 3);  // act states, and observe states per distinct O row
  CHECK(concert.action_dependent());
  // tiger: 0.15000000000000002 is not 3/20, so the O row sums above 1
  fails([&] { import("tiger.symbolic.pomdp", exact); }, "line 25");
  auto imported = import("tiger.symbolic.pomdp", rational);
  const Model& tiger = imported.first;  // not a structured binding: the lambda below captures it
  const ImportReport& rt = imported.second;
  CHECK(rt.largest_change == Rational(1, 50000000000000000));
  const int heard = [&] {
    for (int k = 0; k < tiger.n_states(); ++k)
      if (tiger.states[k] == "tiger-left@listen") return k;
    return -1;
  }();
  REQUIRE(heard >= 0);
  CHECK(tiger.emission[heard][0][tiger.index_of_observation("tiger-right")] == Rational(3, 20));
  auto [tiger_n, rtn] = import("tiger.symbolic.pomdp", normal);
  CHECK(rtn.largest_change > 0);
  CHECK(rtn.largest_change < Rational(1, 10000000000000000));
  // 1d: 0.333333 three times (line 14 of the file)
  fails([&] { import("1d.pomdp", exact); }, "line 14");
  fails([&] { import("1d.pomdp", exact); }, "999999/1000000");
  auto [oned, r1] = import("1d.pomdp", ImportOptions{Rational(1, 100000), false});
  CHECK(r1.largest_change == Rational(1, 3000000));
  // mini-hall2's T: * : 12 has no row
  fails([&] { import("mini-hall2.pomdp", exact); }, "line 54");
  fails([&] { import("mini-hall2.pomdp", normal); }, "expects 13 probabilities");
  // maze2: 1/13 as 0.07692307692; state 0 spreads the start; 'done' only at the goal
  fails([&] { import("maze2_sl0.drn", exact, true); }, "start distribution");
  auto [maze, rm] = import("maze2_sl0.drn", rational, true);
  CHECK(rm.file_states == 14);
  int initial = 0;
  for (const auto& v : maze.initial) initial += v == Rational(1, 13) ? 1 : 0;
  CHECK(initial == 13);
  fails([&] { import("maze2_sl0.drn", ImportOptions{Rational(1, 1000000000), false, "refuse"}, true); }, "does not offer action");
}

TEST_CASE("malformed files: truncated, corrupted, unknown names, negative numbers, bad counts, binary junk", "[import]") {
  const std::string tiger = [] {
    std::ifstream in(shared_path("data/pomdp/tiger.symbolic.pomdp"));
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
  }();
  const std::string maze = [] {
    std::ifstream in(shared_path("data/pomdp/maze2_sl0.drn"));
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
  }();
  const ImportOptions opts{Rational(1, 1000000000), false};
  auto error_of = [&](const std::string& text, bool drn) -> std::string {
    try {
      write_and_import(text, drn, opts);
    } catch (const InputError& e) {
      return e.what();
    }
    return "";
  };
  auto replace = [](std::string s, const std::string& from, const std::string& to) {
    auto k = s.find(from);
    REQUIRE(k != std::string::npos);
    return s.replace(k, from.size(), to);
  };
  // every truncation of both files is an error naming a place, or (cut after a whole spec) a
  // model; never a crash
  for (std::size_t cut = 0; cut < tiger.size(); cut += 7) {
    const std::string e = error_of(tiger.substr(0, cut), false);
    if (!e.empty())
      CHECK((e.find("line") != std::string::npos || e.find("never given") != std::string::npos ||
             e.find("no states") != std::string::npos || e.find("no actions") != std::string::npos ||
             e.find("no observations") != std::string::npos));
  }
  for (std::size_t cut = 0; cut < maze.size(); cut += 5) {
    const std::string e = error_of(maze.substr(0, cut), true);
    if (cut + 40 < maze.size()) CHECK(!e.empty());
  }
  CHECK(error_of(replace(tiger, "T: listen : tiger-left : tiger-left : 1.0", "T: listen : tiger-middle : tiger-left : 1.0"), false)
            .find("unknown state 'tiger-middle'") != std::string::npos);
  CHECK(error_of(replace(tiger, "O: listen : tiger-left : tiger-left 0.85", "O: listen : tiger-left : tiger-left -0.85"), false)
            .find("negative") != std::string::npos);
  CHECK(error_of(replace(tiger, "states: tiger-left tiger-right", "states: 3"), false).find("unknown state") != std::string::npos);
  CHECK(error_of(replace(tiger, "actions: listen open-left open-right", "actions: listen open-left"), false)
            .find("unknown action 'open-right'") != std::string::npos);
  CHECK(error_of(replace(tiger, "T: * : * : * 0.0", "T: * : * : * zero"), false).find("line 9") != std::string::npos);
  CHECK(error_of(std::string("\x7f" "ELF\x02\x01\x01", 7), false).find("control character") != std::string::npos);
  CHECK(error_of(std::string("\x89PNG\r\n\x1a\n", 8), true).find("control character") != std::string::npos);
  CHECK(error_of(replace(maze, "@nr_states\n15", "@nr_states\n16"), true).find("@nr_states says 16") != std::string::npos);
  CHECK(error_of(replace(maze, "\t\t2 : 1\n", "\t\t99 : 1\n"), true).find("state 99") != std::string::npos);
  CHECK(error_of(replace(maze, "@type: POMDP", "@type: CTMC"), true).find("POMDPs only") != std::string::npos);
  CHECK(error_of(replace(maze, "state 1 {1} [0]", "state 1 [0]"), true).find("no observation") != std::string::npos);
  CHECK(error_of(replace(maze, "\t\t2 : 1\n", "\t\t2 : -1\n"), true).find("negative") != std::string::npos);
  // placeholders stand for numbers
  const std::string placed = replace(replace(maze, "@model", "@placeholders\n$p : 1\n@model"), "\t\t2 : 1\n", "\t\t2 : $p\n");
  CHECK(error_of(placed, true).empty());
  CHECK(error_of(replace(placed, "$p : 1", "$q : 1"), true).find("unknown placeholder $p") != std::string::npos);
  CHECK(error_of(replace(tiger, "observations: tiger-left tiger-right", "observations: tiger-left tiger-left"), false)
            .find("appears twice") != std::string::npos);
}

TEST_CASE("Cassandra's start forms, identity and uniform, numbered references, comments", "[import]") {
  const std::string head =
      "# comment\nvalues: cost\nstates: a b c\nactions: 2\nobservations: x y\n";
  const std::string body = "T: * identity\nT: 1 : 2 uniform\nO: * uniform\nO: 0 : a 1.0 0.0  # trailing comment\n";
  auto start_of = [&](const std::string& start) {
    ImportReport r;
    Model m = import_cassandra_text(head + start + body, "f", ImportOptions{}, r);
    std::vector<Rational> act(m.initial.begin(), m.initial.begin() + 3);
    return std::make_pair(act, m);
  };
  CHECK(start_of("start: b\n").first == std::vector<Rational>{0, 1, 0});
  CHECK(start_of("start: 2\n").first == std::vector<Rational>{0, 0, 1});
  CHECK(start_of("start: uniform\n").first == std::vector<Rational>(3, Rational(1, 3)));
  CHECK(start_of("").first == std::vector<Rational>(3, Rational(1, 3)));
  CHECK(start_of("start: 0.5 0.25 0.25\n").first == std::vector<Rational>{Rational(1, 2), Rational(1, 4), Rational(1, 4)});
  CHECK(start_of("start include: a c\n").first == std::vector<Rational>{Rational(1, 2), 0, Rational(1, 2)});
  CHECK(start_of("start exclude: a\n").first == std::vector<Rational>{0, Rational(1, 2), Rational(1, 2)});
  auto [start, m] = start_of("start: a\n");
  // T: * identity, then action 1 at c uniform: the act state c moves to each observe state with 1/3
  const int c = 2, act1 = 1;
  Rational to_observe = 0;
  for (int k = 3; k < m.n_states(); ++k) to_observe += m.transition_by_action[act1][c][k];
  CHECK(to_observe == 1);
  int targets = 0;
  for (int k = 3; k < m.n_states(); ++k) targets += m.transition_by_action[act1][c][k] == Rational(1, 3) ? 1 : 0;
  CHECK(targets == 3);
  // action 0 at a observes x surely; elsewhere x and y are uniform: observe states split by row
  CHECK(m.index_of_observation("x") == 0);
  bool split = false;
  for (const auto& name : m.states) split = split || name == "a@0";
  CHECK(split);
  // errors: a start vector of the wrong length, identity in O:, a count as a name
  auto error = [&](const std::string& text) {
    try {
      ImportReport r;
      import_cassandra_text(text, "f", ImportOptions{}, r);
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  CHECK(error(head + "start: 0.5 0.5\n" + body).find("2 probabilities for 3 states") != std::string::npos);
  CHECK(error(head + "T: * identity\nO: * identity\n").find("identity' is for T: matrices only") != std::string::npos);
  CHECK(error(head + "start exclude: a b c\n" + body).find("excludes every state") != std::string::npos);
  CHECK(error("states: 1a b\nactions: 1\nobservations: 1\n").find("begins with a digit") != std::string::npos);
  CHECK(error(head + body + "T: 5 : a : a 1.0\n").find("action number 5 is out of range") != std::string::npos);
  CHECK(error(head + body + "states: a\n").find("after the T:/O:/R: specifications") != std::string::npos);
  CHECK(error(head + body + "T: 0 : a : a 1.0 0.5\n").find("line 10, column 18") != std::string::npos);
}

namespace {
std::string published_text(const std::string& name) {
  std::ifstream in(shared_path("data/pomdp/" + name));
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::string import_error(const std::string& text, bool drn, const ImportOptions& options) {
  try {
    ImportReport r;
    if (drn) import_drn_text(text, "f", options, r);
    else import_cassandra_text(text, "f", options, r);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

// The tolerance a refusal's fix names ("... (fix: pass rationalize = 2e-6, ..." as the library
// words it; the CLI says --rationalize 2e-6), or "" for none.
std::string suggested_tolerance(const std::string& error) {
  const std::string key = "(fix: pass rationalize = ";
  const auto k = error.find(key);
  if (k == std::string::npos) return "";
  return error.substr(k + key.size(), error.find(',', k) - k - key.size());
}

// A reading of Cassandra's format written for these tests alone (the importer's parser is what
// they check): the preamble's counts or names, start: as a vector or uniform (none: uniform),
// T: and O: in entry, row and matrix forms with * wildcards, later entries overriding, R: read
// past. Numbers are the decimals' exact values; with `rationalize`, each one's simplest fraction
// within it. Every row must then sum to exactly 1 (these files need no remainder placed).
FilePomdp published_tables(const std::string& text, const std::optional<Rational>& rationalize = std::nullopt) {
  std::string spaced;
  for (std::size_t i = 0; i < text.size(); ++i) {
    if (text[i] == '#') {
      while (i + 1 < text.size() && text[i + 1] != '\n') ++i;
      continue;
    }
    spaced += text[i] == ':' ? std::string(" : ") : std::string(1, text[i]);
  }
  std::istringstream in(spaced);
  std::vector<std::string> w;
  for (std::string s; in >> s;) w.push_back(s);
  std::size_t i = 0;
  auto keyword = [&](std::size_t k) {
    static const std::vector<std::string> all{"discount", "values", "states", "actions", "observations", "start", "T", "O", "R"};
    return k + 1 < w.size() && w[k + 1] == ":" && std::find(all.begin(), all.end(), w[k]) != all.end();
  };
  auto digits = [](const std::string& s) {
    return !s.empty() && std::all_of(s.begin(), s.end(), [](char c) { return c >= '0' && c <= '9'; });
  };
  std::vector<std::string> states, actions, observations;
  while (i < w.size() && keyword(i) && w[i] != "start" && w[i] != "T" && w[i] != "O" && w[i] != "R") {
    const std::string key = w[i];
    i += 2;
    if (key == "discount" || key == "values") {
      ++i;
      continue;
    }
    auto& names = key == "states" ? states : key == "actions" ? actions : observations;
    if (digits(w[i])) {
      for (int k = 0; k < std::stoi(w[i]); ++k) names.push_back(std::to_string(k));
      ++i;
    } else {
      while (i < w.size() && !keyword(i)) names.push_back(w[i++]);
    }
  }
  FilePomdp f;
  f.N = static_cast<int>(states.size()), f.A = static_cast<int>(actions.size()), f.Z = static_cast<int>(observations.size());
  REQUIRE(f.N * f.A * f.Z > 0);
  auto number = [&]() {
    REQUIRE(i < w.size());
    auto v = parse_rational(w[i++]);
    REQUIRE(v);
    return *v;
  };
  f.start.assign(f.N, Rational(1, f.N));
  f.t.assign(f.A, std::vector<std::vector<Rational>>(f.N, std::vector<Rational>(f.N, Rational(0))));
  f.o.assign(f.A, std::vector<std::vector<Rational>>(f.N, std::vector<Rational>(f.Z, Rational(0))));
  if (i < w.size() && w[i] == "start" && keyword(i)) {
    i += 2;
    if (w[i] == "uniform") ++i;
    else
      for (auto& v : f.start) v = number();
  }
  auto refs = [&](const std::vector<std::string>& names) {
    REQUIRE(i < w.size());
    const std::string r = w[i++];
    std::vector<int> out;
    if (r == "*") {
      for (int k = 0; k < static_cast<int>(names.size()); ++k) out.push_back(k);
      return out;
    }
    auto it = std::find(names.begin(), names.end(), r);
    if (it != names.end()) return std::vector<int>{static_cast<int>(it - names.begin())};
    REQUIRE(digits(r));
    return std::vector<int>{std::stoi(r)};
  };
  while (i < w.size()) {
    REQUIRE(keyword(i));
    const std::string key = w[i];
    i += 2;
    if (key == "R") {
      while (i < w.size() && !keyword(i)) ++i;
      continue;
    }
    REQUIRE((key == "T" || key == "O"));
    auto& table = key == "T" ? f.t : f.o;
    const int C = key == "T" ? f.N : f.Z;
    const auto& columns = key == "T" ? states : observations;
    const auto as = refs(actions);
    auto row_of = [&]() {  // C numbers, or uniform
      std::vector<Rational> row;
      if (w[i] == "uniform") {
        ++i;
        return std::vector<Rational>(C, Rational(1, C));
      }
      for (int c = 0; c < C; ++c) row.push_back(number());
      return row;
    };
    if (w[i] == ":") {
      ++i;
      const auto rows = refs(states);
      if (w[i] == ":") {
        ++i;
        const auto cols = refs(columns);
        if (w[i] == ":") ++i;
        const Rational v = number();
        for (int a : as)
          for (int r : rows)
            for (int c : cols) table[a][r][c] = v;
      } else {
        const auto row = row_of();
        for (int a : as)
          for (int r : rows) table[a][r] = row;
      }
    } else {
      std::vector<std::vector<Rational>> matrix;
      if (w[i] == "identity") {
        ++i;
        for (int r = 0; r < f.N; ++r) {
          matrix.emplace_back(C, Rational(0));
          matrix.back()[r] = 1;
        }
      } else if (w[i] == "uniform") {
        ++i;
        matrix.assign(f.N, std::vector<Rational>(C, Rational(1, C)));
      } else {
        for (int r = 0; r < f.N; ++r) matrix.push_back(row_of());
      }
      for (int a : as) table[a] = matrix;
    }
  }
  auto finish_row = [&](std::vector<Rational>& row) {
    Rational sum = 0;
    for (auto& v : row) sum += v = rationalize ? simplest_rational_within(v, *rationalize) : v;
    REQUIRE(sum == 1);
  };
  finish_row(f.start);
  for (int a = 0; a < f.A; ++a)
    for (int s = 0; s < f.N; ++s) finish_row(f.t[a][s]), finish_row(f.o[a][s]);
  return f;
}

// Every action/observation sequence y = (a_0, z_1, ..., a_{T-1}, z_T) of the file under the
// uniform memory-0 policy, enumerated on the file's matrices: leaf(P(s0, y) for each s0) for each
// y with mass. A depth-first walk keeping P(s0, s_t, prefix) for the pairs with mass; the last
// step sums out the last state at once, through step[a][s][z] = sum_u T(u|s, a) O(z|a, u) / |A|.
template <class Num>
void each_file_sequence(const FilePomdp& f, int T, const std::function<void(const std::vector<Num>&)>& leaf) {
  auto num = [](const Rational& q) {
    if constexpr (std::is_same_v<Num, double>) return q.convert_to<double>();
    else return q;
  };
  struct Mass {
    int s0, s;
    Num p;
  };
  // the moves T(u|s, a) / |A| with mass, and the last steps' (z, sum_u T(u|s, a) O(z|a, u) / |A|) with mass
  std::vector<std::vector<std::vector<std::pair<int, Num>>>> move(f.A, std::vector<std::vector<std::pair<int, Num>>>(f.N)),
      last(f.A, std::vector<std::vector<std::pair<int, Num>>>(f.N));
  for (int a = 0; a < f.A; ++a)
    for (int s = 0; s < f.N; ++s) {
      for (int u = 0; u < f.N; ++u)
        if (f.t[a][s][u] != 0) move[a][s].emplace_back(u, num(f.t[a][s][u] / f.A));
      for (int z = 0; z < f.Z; ++z) {
        Rational p = 0;
        for (int u = 0; u < f.N; ++u) p += f.t[a][s][u] * f.o[a][u][z];
        if (p != 0) last[a][s].emplace_back(z, num(p / f.A));
      }
    }
  std::vector<Mass> level;
  for (int s = 0; s < f.N; ++s)
    if (f.start[s] != 0) level.push_back({s, s, num(f.start[s])});
  std::vector<Num> moved(static_cast<std::size_t>(f.N * f.N), Num(0)), by_z_s0(static_cast<std::size_t>(f.Z * f.N), Num(0));
  std::vector<int> touched;
  std::function<void(const std::vector<Mass>&, int)> walk = [&](const std::vector<Mass>& node, int t) {
    for (int a = 0; a < f.A; ++a) {
      if (t + 1 == T) {  // the last step: P(s0, y z) for every z at once
        for (const Mass& m : node)
          for (const auto& [z, p] : last[a][m.s]) by_z_s0[z * f.N + m.s0] += m.p * p;
        for (int z = 0; z < f.Z; ++z) {
          std::vector<Num> by_s0(by_z_s0.begin() + z * f.N, by_z_s0.begin() + (z + 1) * f.N);
          std::fill(by_z_s0.begin() + z * f.N, by_z_s0.begin() + (z + 1) * f.N, Num(0));
          if (std::any_of(by_s0.begin(), by_s0.end(), [](const Num& p) { return p != 0; })) leaf(by_s0);
        }
        continue;
      }
      touched.clear();
      for (const Mass& m : node)
        for (const auto& [u, p] : move[a][m.s]) {
          const int k = m.s0 * f.N + u;
          if (moved[k] == 0) touched.push_back(k);
          moved[k] += m.p * p;
        }
      std::vector<Mass> after;
      for (int k : touched) after.push_back({k / f.N, k % f.N, moved[k]}), moved[k] = 0;
      for (int z = 0; z < f.Z; ++z) {
        std::vector<Mass> child;
        for (const Mass& m : after)
          if (f.o[a][m.s][z] != 0) child.push_back({m.s0, m.s, m.p * num(f.o[a][m.s][z])});
        if (!child.empty()) walk(child, t + 1);
      }
    }
  };
  walk(level, 0);
}

// H(S0 | Y) in bits of the file at horizon T, as an MPFI interval at 256 bits over the exact
// joint probabilities (so a certified reference, independent of the engine's logarithms).
std::pair<Rational, Rational> file_entropy_certified(const FilePomdp& f, int T) {
  mpfi_t sum, x;
  mpfi_init2(sum, 256);
  mpfi_init2(x, 256);
  mpfi_set_ui(sum, 0);
  each_file_sequence<Rational>(f, T, [&](const std::vector<Rational>& by_s0) {
    Rational py = 0;
    for (const auto& p : by_s0) py += p;
    for (const auto& p : by_s0) {
      if (p == 0) continue;
      const Rational ratio = py / p;
      mpfi_set_q(x, ratio.backend().data());
      mpfi_log2(x, x);
      mpfi_mul_q(x, x, p.backend().data());
      mpfi_add(sum, sum, x);
    }
  });
  mpfr_t end;
  mpfr_init2(end, 256);
  Rational lo, hi;
  mpfi_get_left(end, sum);
  mpfr_get_q(lo.backend().data(), end);
  mpfi_get_right(end, sum);
  mpfr_get_q(hi.backend().data(), end);
  mpfr_clear(end);
  mpfi_clear(x);
  mpfi_clear(sum);
  return {lo, hi};
}
}  // namespace

TEST_CASE("--rationalize keeps every row the file gives within the tolerance summing to exactly 1", "[import]") {
  // six entries read as 1/7 and one as a simplest fraction near 0.142858: they miss 1, while the
  // file's row sums to exactly 1; the remainder goes to the entry it moves least
  const std::string head = "states: 7\nactions: 1\nobservations: 1\nstart: ";
  const std::string row = "0.142858 0.142857 0.142857 0.142857 0.142857 0.142857 0.142857";
  const std::string body = "\nT: 0 identity\nO: 0 uniform\n";
  const Rational tol(1, 10000000);
  std::vector<Rational> file, simplest;
  Rational simplest_sum = 0;
  for (const char* x : {"0.142858", "0.142857", "0.142857", "0.142857", "0.142857", "0.142857", "0.142857"}) {
    file.push_back(*parse_rational(x));
    simplest.push_back(simplest_rational_within(file.back(), tol));
    simplest_sum += simplest.back();
  }
  REQUIRE(simplest_sum != 1);  // rationalizing each number alone breaks the row
  const Rational remainder = 1 - simplest_sum;
  // the entry it moves least, from the file's number: the first of the six 1/7 or the odd one
  const Rational move_odd = abs(simplest[0] + remainder - file[0]), move_seventh = abs(simplest[1] + remainder - file[1]);
  REQUIRE(move_odd != move_seventh);
  const std::size_t taker = move_seventh < move_odd ? 1 : 0;
  ImportReport r;
  Model m = import_cassandra_text(head + row + body, "f", ImportOptions{tol, false}, r);
  Rational sum = 0;
  for (int s = 0; s < 7; ++s) {
    sum += m.initial[s];
    CHECK(m.initial[s] == simplest[s] + (static_cast<std::size_t>(s) == taker ? remainder : Rational(0)));
  }
  CHECK(sum == 1);
  // the report: the largest change from the file's numbers, and a note naming the remainder
  Rational largest = 0;
  for (int s = 0; s < 7; ++s) largest = std::max(largest, Rational(abs(m.initial[s] - file[s])));
  CHECK(r.largest_change == largest);
  CHECK(r.largest_change > tol);  // the entry moved changes by the remainder, more than TOL here
  bool noted = false;
  for (const auto& n : r.notes) noted = noted || (n.find("in 1 row the simplest fractions did not sum to 1") != std::string::npos &&
                                                  n.find("'" + std::to_string(taker) + "' of the start distribution") != std::string::npos);
  CHECK(noted);
  // without a tolerance the row is exact and unchanged
  ImportReport exact;
  CHECK(import_cassandra_text(head + row + body, "f", ImportOptions{}, exact).initial[0] == file[0]);
  CHECK(exact.largest_change == 0);
  // a row the file gives farther from 1 than the tolerance is refused, even if its fractions
  // could be completed
  CHECK(import_error(head + "0.5 0.5 0.5 0 0 0 0" + body, false, ImportOptions{Rational(1, 100), false}).find("sums to 3/2") !=
        std::string::npos);
  // the published files whose rows sum to 1 but whose simplest fractions do not: 4x3's start at
  // 1e-9 (refused before), hallway's rows at 1e-6; every row of the model sums to 1 (its loader
  // checks) and each file's numbers moved by what the report says
  for (const auto& [name, t] : std::vector<std::pair<std::string, Rational>>{{"4x3.95.POMDP", Rational(1, 1000000000)},
                                                                             {"hallway.POMDP", Rational(1, 1000000)}}) {
    INFO(name);
    ImportReport pr;
    Model pm = import_cassandra(shared_path("data/pomdp/" + name), ImportOptions{t, false}, pr);
    const FilePomdp as_published = published_tables(published_text(name));
    Rational moved = 0;
    for (int s = 0; s < as_published.N; ++s) moved = std::max(moved, Rational(abs(pm.initial[s] - as_published.start[s])));
    CHECK(moved > 0);
    CHECK(moved <= pr.largest_change);
    bool completed = false;
    for (const auto& n : pr.notes) completed = completed || n.find("the simplest fractions did not sum to 1") != std::string::npos;
    CHECK(completed);
  }
}

TEST_CASE("a refusal's fix names the option that imports the file, computed from its rows", "[import]") {
  const std::string head = "states: 3\nactions: 1\nobservations: 1\nstart: ";
  const std::string body = "\nT: 0 identity\nO: 0 uniform\n";
  // 1.3e-6 from 1: the fix is the next one-digit tolerance, 2e-6, not the one given
  const std::string near = head + "0.3333337 0.3333337 0.3333339" + body;
  for (const auto& given : std::vector<std::optional<Rational>>{std::nullopt, Rational(1, 10000000)}) {
    const std::string e = import_error(near, false, ImportOptions{given, false});
    INFO(e);
    CHECK(suggested_tolerance(e) == "2e-6");
    if (given) CHECK(e.find("rationalize = 1e-7 is less than that") != std::string::npos);
  }
  CHECK(import_error(near, false, ImportOptions{*parse_rational("2e-6"), false}).empty());
  // a tolerance covers the farthest row of the file, not only the first one refused
  CHECK(suggested_tolerance(import_error(head + "0.3333337 0.3333337 0.3333339\nT: 0\n1 0 0\n0 1 0\n0.5 0.499985 0\nO: 0 uniform\n",
                                         false, ImportOptions{})) == "2e-5");
  // below what a double holds: the tolerance is still exact
  const std::string tiny = import_error(head + "0.5 0.5 0." + std::string(401, '0') + "1" + body, false, ImportOptions{});
  CHECK(suggested_tolerance(tiny) == "1e-402");
  CHECK(tiny.find("not exactly 1: 1e-402 from 1") != std::string::npos);
  // far from 1: no tolerance up to 1e-4 would do, the fix is --normalize
  const std::string far = import_error(head + "0.3 0.3 0.3" + body, false, ImportOptions{Rational(1, 1000000), false});
  CHECK(suggested_tolerance(far).empty());
  CHECK(far.find("(fix: pass normalize to divide each row") != std::string::npos);
  CHECK(import_error(head + "0.3 0.3 0.3" + body, false, ImportOptions{std::nullopt, true}).empty());
  // every published file refused for its numbers names a tolerance; the file imports with it
  for (const auto& [name, given, drn] : std::vector<std::tuple<std::string, std::optional<Rational>, bool>>{
           {"1d.pomdp", std::nullopt, false},
           {"1d.pomdp", Rational(1, 1000000000), false},
           {"4x4.95.POMDP", std::nullopt, false},
           {"4x4.95.POMDP", Rational(1, 1000000000), false},
           {"tiger.symbolic.pomdp", std::nullopt, false},
           {"maze2_sl0.drn", std::nullopt, true}}) {
    const std::string e = import_error(published_text(name), drn, ImportOptions{given, false});
    INFO(name << ": " << e);
    const std::string tol = suggested_tolerance(e);
    REQUIRE(!tol.empty());
    if (given) CHECK(*parse_rational(tol) > *given);
    CHECK(import_error(published_text(name), drn, ImportOptions{*parse_rational(tol), false}).empty());
  }
  CHECK(suggested_tolerance(import_error(published_text("1d.pomdp"), false, ImportOptions{})) == "1e-6");
  CHECK(suggested_tolerance(import_error(published_text("4x4.95.POMDP"), false, ImportOptions{})) == "5e-6");
}

TEST_CASE("values: reward, rewards, cost and costs are read and ignored", "[import]") {
  const std::string rest = "\nstates: 1\nactions: 1\nobservations: 1\nT: 0 identity\nO: 0 uniform\n";
  for (const char* v : {"reward", "rewards", "cost", "costs"}) {
    ImportReport r;
    INFO(v);
    CHECK_NOTHROW(import_cassandra_text(std::string("values: ") + v + rest, "f", ImportOptions{}, r));
    CHECK(std::find(r.notes.begin(), r.notes.end(), std::string("values: ") + v +
                                                         " read and ignored (apx computes entropies, not rewards)") != r.notes.end());
  }
  CHECK(import_error("values: points" + rest, false, ImportOptions{}).find("expected reward, rewards, cost or costs") !=
        std::string::npos);
}

TEST_CASE("DRN: interval probabilities are refused with their token and line; missing-action notes in the singular", "[import]") {
  // Storm's interval models: the token, its line and what is not supported
  std::string maze = published_text("maze2_sl0.drn");
  const auto k = maze.find("\t\t2 : 1\n");
  REQUIRE(k != std::string::npos);
  const int line = 1 + static_cast<int>(std::count(maze.begin(), maze.begin() + static_cast<long>(k), '\n'));
  const std::string e = import_error(maze.replace(k, 8, "\t\t2 : [0.1, 0.2]\n"), true, ImportOptions{});
  INFO(e);
  CHECK(e.find("at line " + std::to_string(line) + ", column 7") != std::string::npos);
  CHECK(e.find("'[0.1, 0.2]'") != std::string::npos);
  CHECK(e.find("interval models are not supported") != std::string::npos);
  std::string typed = published_text("maze2_sl0.drn");
  typed.replace(typed.find("@value_type: double"), 19, "@value_type: double-interval");
  CHECK(import_error(typed, true, ImportOptions{}).find("interval models are not supported") != std::string::npos);
  // the missing-action notes count states in the singular and the plural
  ImportReport r;
  import_drn(shared_path("data/pomdp/maze2_sl0.drn"), ImportOptions{Rational(1, 1000000000), false}, r);
  auto noted = [&](const std::string& start) {
    return std::any_of(r.notes.begin(), r.notes.end(), [&](const std::string& n) { return n.rfind(start, 0) == 0; });
  };
  CHECK(noted("1 state does not offer action 'east' (14)"));
  CHECK(noted("13 states do not offer action 'done'"));
  CHECK_FALSE(noted("1 states"));
  // a file given to the other reader: refused naming the reader that reads it
  CHECK(import_error(published_text("maze2_sl0.drn"), false, ImportOptions{}).find("(apx import drn)") != std::string::npos);
  CHECK(import_error(published_text("tiger.symbolic.pomdp"), true, ImportOptions{}).find("(apx import pomdp)") != std::string::npos);
}

namespace {
// A published file imported with the options it needs and its H(S0 | Y) at file horizons 1..3
// under the uniform memory-0 policy (apx: memory 0, uniform; horizon 2T - 1), against the
// brute force on the test's own reading of the file.
void check_published_against_brute_force(const std::string& name, const std::string& text,
                                         const std::optional<Rational>& rationalize) {
  ImportReport r;
  const Model m = import_cassandra_text(text, name, ImportOptions{rationalize, false}, r);
  const FilePomdp f = published_tables(text, rationalize);
  REQUIRE(m.n_actions() == f.A);
  for (int T = 1; T <= 3; ++T) {
    const auto [lo, hi] = file_entropy_certified(f, T);
    EngineOptions o = options(2 * T - 1, Arithmetic::Exact, Mode::Merged);
    o.gradient = false;
    const EngineResult e = evaluate(m, uniform_probabilities(m), o);
    INFO(name << " T=" << T << ": brute force [" << lo.convert_to<double>() << ", " << hi.convert_to<double>() << "], apx ["
              << e.entropy.lower << ", " << e.entropy.upper << "]");
    CHECK(hi - lo < *parse_rational("1e-60"));
    // both enclose the true value: they meet, and the brute force's (1e-60 wide) is a point to them
    CHECK(lower_q(e.entropy) <= hi);
    CHECK(lo <= upper_q(e.entropy));
  }
}
}  // namespace

TEST_CASE("the published network, 4x3, cheese, shuttle and 4x4 files: H(S0|Y) at file horizons 1-3 against a brute force",
          "[import]") {
  check_published_against_brute_force("network.POMDP", published_text("network.POMDP"), std::nullopt);
  check_published_against_brute_force("4x3.95.POMDP", published_text("4x3.95.POMDP"), std::nullopt);
  check_published_against_brute_force("cheese.95.POMDP", published_text("cheese.95.POMDP"), std::nullopt);
  // shuttle starts in one state (H = 0); with a uniform start it is a real case
  check_published_against_brute_force("shuttle.95.POMDP", published_text("shuttle.95.POMDP"), std::nullopt);
  std::string shuttle = published_text("shuttle.95.POMDP");
  const auto k = shuttle.find("start:");
  shuttle.replace(k, shuttle.find("\n\n", k) - k, "start: uniform");
  check_published_against_brute_force("shuttle.95.POMDP (start: uniform)", shuttle, std::nullopt);
  // 4x4's 0.066667 need the tolerance its refusal names
  const std::string tol = suggested_tolerance(import_error(published_text("4x4.95.POMDP"), false, ImportOptions{}));
  REQUIRE(tol == "5e-6");
  check_published_against_brute_force("4x4.95.POMDP", published_text("4x4.95.POMDP"), *parse_rational(tol));
}

// hallway: 60 states, 5 actions, 21 observations, about 5e5 sequences at file horizon 3. apx in
// bounds mode (certified double intervals, enclosures about 1e-13 wide); the brute force in
// doubles. Its error: each P(s0, y) is a sum of products of at most 7 factors over 3 steps (a few
// hundred roundings at most, relative error below 1e-13), and sum_y,s0 P |log2(P(y)/P)| is
// H <= log2(56) < 6 bits, so the doubles are within 1e-11 bits of the exact sum: 1e-10 allowed.
TEST_CASE("the published hallway file: H(S0|Y) at file horizons 1-3 against a brute force in doubles", "[import-slow]") {
  const std::string text = published_text("hallway.POMDP");
  ImportReport r;
  const Model m = import_cassandra_text(text, "hallway.POMDP", ImportOptions{}, r);
  const FilePomdp f = published_tables(text);
  REQUIRE((f.N == 60 && f.A == 5 && f.Z == 21));
  for (int T = 1; T <= 3; ++T) {
    double h = 0;
    each_file_sequence<double>(f, T, [&](const std::vector<double>& by_s0) {
      double py = 0;
      for (double p : by_s0) py += p;
      for (double p : by_s0)
        if (p > 0) h += p * std::log2(py / p);
    });
    EngineOptions o = options(2 * T - 1, Arithmetic::Interval, Mode::Bounds, 2);
    o.gradient = false;
    const EngineResult e = evaluate(m, uniform_probabilities(m), o);
    INFO("T=" << T << ": brute force " << h << ", apx [" << e.entropy.lower << ", " << e.entropy.upper << "]");
    CHECK(encloses(e.entropy, Rational(h), Rational(1, 10000000000)));
  }
}

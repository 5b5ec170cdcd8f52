// `apx prob MODEL --actions ... --observations ...`: P(o_{0:t} | a_{0:t}) exactly.
#include <iostream>
#include <sstream>

#include "apx/common/error.hpp"
#include "cli.hpp"

namespace apx::cli {

namespace {
// Splits at commas, keeping empty items so that "a," is an error, not "a".
std::vector<std::string> split(const std::string& s) {
  std::vector<std::string> out(1);
  for (char c : s) {
    if (c == ',')
      out.emplace_back();
    else
      out.back() += c;
  }
  return out;
}
}  // namespace

void add_prob(CLI::App& app) {
  struct Args {
    std::string model, actions, observations, s0;
    bool json = false, has_s0 = false;
  };
  auto args = std::make_shared<Args>();
  auto* cmd = app.add_subcommand("prob", "P(o_{0:t} | a_{0:t}) (open loop, Proposition 2), exactly, optionally given s0");
  add_model_argument(cmd, args->model);
  cmd->add_option("--actions", args->actions, "comma-separated action names a_0,...,a_t")->required();
  cmd->add_option("--observations", args->observations, "comma-separated observation names o_0,...,o_t")->required();
  cmd->add_option("--s0", args->s0, "condition on this initial state");
  add_json_flag(cmd, args->json, "print JSON");
  cmd->callback([args, cmd] {
    args->has_s0 = cmd->count("--s0") > 0;
    Model m = load_model(args->model);
    std::vector<int> as, os;
    for (const auto& n : split(args->actions)) {
      int a = m.index_of_action(n);
      if (a < 0) throw InputError("", "--actions", "unknown action \"" + excerpt(n) + "\"", "use the model's action names");
      as.push_back(a);
    }
    for (const auto& n : split(args->observations)) {
      int o = m.index_of_observation(n);
      if (o < 0) throw InputError("", "--observations", "unknown observation \"" + excerpt(n) + "\"", "use the model's observation names");
      os.push_back(o);
    }
    if (as.size() != os.size() || as.empty())
      throw InputError("", "--actions", "give as many actions as observations, at least one");
    int s0 = -1;
    if (args->has_s0) {
      for (int s = 0; s < m.n_states(); ++s)
        if (m.states[s] == args->s0) s0 = s;
      if (s0 < 0) throw InputError("", "--s0", "unknown state \"" + excerpt(args->s0) + "\"", "use the model's state names");
    }
    Rational pr = sequence_probability(m, as, os, s0);
    if (args->json)
      std::cout << nlohmann::json{{"arithmetic", "exact"}, {"probability", pr.str()}}.dump() << "\n";
    else
      std::cout << "P(o | a" << (s0 >= 0 ? ", s0=" + args->s0 : "") << ") = " << pr.str() << " (exact) ~ "
                << to_display(pr) << "\n";
    throw CLI::RuntimeError(0);
  });
}

}  // namespace apx::cli

// Storm's explicit DRN format, for POMDPs: a header (@type: POMDP, @value_type, @parameters,
// @reward_models, @nr_states, @nr_choices) and @model, where each `state ID {OBS} [rewards]
// labels...` is followed by its `action NAME [rewards]` blocks of `TARGET : PROB` lines.
// Each state carries one observation, seen on arrival (s_0's too); actions are per state.
// Rewards and labels other than `init` are read past.
#include <algorithm>
#include <cctype>
#include <map>
#include <set>
#include <sstream>

#include "apx/common/error.hpp"
#include "observe_act.hpp"

namespace apx {

namespace {
using importers::NumberReader;
using importers::ObserveActPomdp;
using importers::Where;

constexpr long kMaxStates = 20000;

struct Choice {
  std::string action;
  Where at;
  std::vector<std::pair<long, Rational>> targets;
};
struct State {
  long id = 0;
  long observation = 0;
  bool init = false;
  Where at;
  std::vector<Choice> choices;
};

std::vector<std::string> words(const std::string& line) {
  std::vector<std::string> out;
  std::istringstream ss(line);
  for (std::string w; ss >> w;) out.push_back(w);
  return out;
}
bool is_count(const std::string& s) {
  return !s.empty() && s.size() <= 9 && std::all_of(s.begin(), s.end(), [](char c) { return std::isdigit(static_cast<unsigned char>(c)); });
}
// the text with its [ ... ] groups (rewards) removed
std::string without_brackets(const std::string& s) {
  std::string out;
  int depth = 0;
  for (char c : s) {
    if (c == '[') ++depth;
    else if (c == ']') depth = std::max(0, depth - 1);
    else if (depth == 0) out += c;
  }
  return out;
}

class DrnParser {
 public:
  DrnParser(const std::string& text, const std::string& file, const ImportOptions& options, ImportReport& report)
      : text_(text), file_(file), options_(options), numbers_(file), report_(report) {}

  ObserveActPomdp parse() {
    header();
    model();
    return build();
  }

 private:
  // At the line's first word unless a column is given.
  [[noreturn]] void fail(int line, const std::string& what, const std::string& fix, int column = 0) const {
    if (column == 0) column = line >= 1 && line < static_cast<int>(first_column_.size()) ? first_column_[line] : 1;
    throw InputError(file_, Where{line, column}.text(), what, fix);
  }
  bool next_line(std::string& line) {
    while (pos_ < text_.size()) {
      std::size_t end = text_.find('\n', pos_);
      if (end == std::string::npos) end = text_.size();
      line = text_.substr(pos_, end - pos_);
      pos_ = end + 1;
      ++line_no_;
      if (!line.empty() && line.back() == '\r') line.pop_back();
      const auto first = line.find_first_not_of(" \t");
      first_column_.resize(static_cast<std::size_t>(line_no_) + 1, 1);
      first_column_[line_no_] = first == std::string::npos ? 1 : static_cast<int>(first) + 1;
      for (unsigned char c : line)
        if ((c < 0x20 && c != '\t') || c == 0x7f)
          fail(line_no_, "a control character (byte " + std::to_string(c) + ")", "this does not look like a text DRN file");
      const auto w = words(line);
      if (w.empty() || line.compare(line.find_first_not_of(" \t"), 2, "//") == 0) continue;
      return true;
    }
    return false;
  }

  void header() {
    std::string line;
    std::string section;
    while (next_line(line)) {
      const auto w = words(line);
      if (w[0] == "@model") {
        if (type_.empty()) fail(line_no_, "@model before @type", "begin with @type: POMDP");
        return;
      }
      if (w[0][0] == '@') {
        section = w[0];
        if (section == "@type:") {
          type_ = w.size() > 1 ? w[1] : "";
          if (type_ != "POMDP")
            fail(line_no_, "@type: " + type_ + ": apx imports POMDPs only",
                 type_ == "MDP" || type_ == "DTMC" ? "a fully observed model has no observations to choose: export it as a POMDP"
                                                   : "export the model as a POMDP");
        } else if (section == "@value_type:") {
          const std::string v = w.size() > 1 ? w[1] : "";
          if (v.find("interval") != std::string::npos)
            fail(line_no_, "@value_type: " + v + ": interval models are not supported (apx needs one probability per transition)",
                 "instantiate the intervals and export with double or rational values");
          if (v != "double" && v != "rational" && v != "exact")
            fail(line_no_, "@value_type: " + v + " is not a number type apx reads (intervals and rational functions are not)",
                 "export with double or rational values");
        }
        continue;
      }
      if (section == "@placeholders") {  // $name : value, used in place of a number below
        const auto colon = line.find(':');
        std::string name = line.substr(0, colon == std::string::npos ? 0 : colon);
        name.erase(name.find_last_not_of(" \t") + 1);
        name.erase(0, name.find_first_not_of(" \t"));
        if (colon == std::string::npos || name.size() < 2 || name[0] != '$')
          fail(line_no_, "expected '$name : value' in @placeholders, found '" + excerpt(line) + "'", "write $p : 0.5");
        std::string value = line.substr(colon + 1);
        value.erase(0, value.find_first_not_of(" \t"));
        value.erase(value.find_last_not_of(" \t") + 1);
        placeholders_[name] = value;
        continue;
      }
      if (section == "@parameters") fail(line_no_, "a parametric model (@parameters lists " + w[0] + ")", "instantiate the parameters first");
      if (section == "@nr_states") {
        if (!is_count(w[0])) fail(line_no_, "@nr_states is not a count: '" + excerpt(w[0]) + "'", "give the number of states");
        declared_states_ = std::stol(w[0]);
        if (declared_states_ > kMaxStates) fail(line_no_, "@nr_states " + w[0] + " is more than the importer holds (20000)", "import a smaller model");
      }
      if (section == "@nr_choices" && !is_count(w[0])) fail(line_no_, "@nr_choices is not a count: '" + excerpt(w[0]) + "'", "give the number of choices");
      if (section == "@nr_choices") declared_choices_ = std::stol(w[0]);
    }
    fail(line_no_, "the file ends before @model",
         type_.empty() ? "no @type: line either, so this is not a DRN file; a Cassandra .pomdp file is read by the .pomdp "
                         "importer (apx import pomdp)"
                       : "a DRN file has a header and then @model");
  }

  void model() {
    std::string line;
    while (next_line(line)) {
      const std::string body = without_brackets(line);
      const auto w = words(body);
      if (w.empty()) continue;
      if (w[0] == "state") {
        if (w.size() < 2 || !is_count(w[1])) fail(line_no_, "expected 'state ID {OBSERVATION}', found '" + excerpt(line) + "'", "give the state's number");
        State s;
        s.id = std::stol(w[1]);
        s.at = {line_no_, first_column_[line_no_]};
        if (index_.count(s.id)) fail(line_no_, "state " + w[1] + " is given twice (first at line " + std::to_string(states_[index_[s.id]].at.line) + ")", "number states once each");
        bool observed = false;
        for (std::size_t k = 2; k < w.size(); ++k) {
          if (w[k].front() == '{') {
            std::string o = w[k].substr(1);
            if (!o.empty() && o.back() == '}') o.pop_back();
            if (!is_count(o)) fail(line_no_, "the observation '" + excerpt(w[k]) + "' is not {NUMBER}", "write {0}, {1}, ...");
            s.observation = std::stol(o);
            observed = true;
          } else if (w[k] == "init") {
            s.init = true;
          }
        }
        if (!observed) fail(line_no_, "state " + w[1] + " has no observation {k}", "every POMDP state carries one observation");
        if (static_cast<long>(states_.size()) >= kMaxStates) fail(line_no_, "more than 20000 states", "import a smaller model");
        index_[s.id] = states_.size();
        states_.push_back(std::move(s));
      } else if (w[0] == "action") {
        if (states_.empty()) fail(line_no_, "an action before the first state", "actions follow their state line");
        if (w.size() < 2) fail(line_no_, "an action without a name", "write 'action NAME'");
        for (const auto& c : states_.back().choices)
          if (c.action == w[1]) fail(line_no_, "state " + std::to_string(states_.back().id) + " offers action '" + excerpt(w[1]) + "' twice", "give each action once per state");
        states_.back().choices.push_back(Choice{w[1], {line_no_, first_column_[line_no_]}, {}});
      } else {
        // TARGET : PROB
        std::string joined;
        for (const auto& x : w) joined += x;
        const auto colon = joined.find(':');
        if (colon == std::string::npos || colon == 0)
          fail(line_no_, "expected 'state ...', 'action ...' or 'TARGET : PROBABILITY', found '" + excerpt(line) + "'", "check the line");
        if (states_.empty() || states_.back().choices.empty())
          fail(line_no_, "a transition before any action", "transitions follow their action line");
        // an interval [lo, hi] (Storm's interval models): without_brackets took it for rewards
        const auto raw_colon = line.find(':');
        const auto raw_value = raw_colon == std::string::npos ? std::string::npos : line.find_first_not_of(" \t", raw_colon + 1);
        if (raw_value != std::string::npos && line[raw_value] == '[') {
          const auto close = line.find(']', raw_value);
          fail(line_no_,
               "the transition probability '" +
                   excerpt(line.substr(raw_value, close == std::string::npos ? std::string::npos : close - raw_value + 1)) +
                   "' is an interval: interval models are not supported (apx needs one probability per transition)",
               "instantiate the intervals (one number each) before exporting the POMDP", static_cast<int>(raw_value) + 1);
        }
        const std::string target = joined.substr(0, colon);
        if (!is_count(target)) fail(line_no_, "the target '" + excerpt(target) + "' is not a state number", "write TARGET : PROBABILITY");
        std::string value = joined.substr(colon + 1);
        if (!value.empty() && value[0] == '$') {
          auto it = placeholders_.find(value);
          if (it == placeholders_.end()) fail(line_no_, "unknown placeholder " + excerpt(value), "define it under @placeholders");
          value = it->second;
        }
        const auto line_colon = line.find(':');
        const auto at = line_colon == std::string::npos ? std::string::npos : line.find_first_not_of(" \t", line_colon + 1);
        Rational v = numbers_.probability(value, Where{line_no_, at == std::string::npos ? 1 : static_cast<int>(at) + 1},
                                          "the transition probability");
        auto& targets = states_.back().choices.back().targets;
        const long id = std::stol(target);
        for (const auto& [u, x] : targets)
          if (u == id) fail(line_no_, "target " + target + " appears twice in this action", "give each target once");
        targets.emplace_back(id, v);
      }
    }
    if (states_.empty()) fail(line_no_, "@model lists no states", "the file is truncated or empty");
  }

  ObserveActPomdp build() {
    check_structure();
    std::vector<std::size_t> inits;
    for (std::size_t k = 0; k < states_.size(); ++k)
      if (states_[k].init) inits.push_back(k);
    if (inits.size() != 1)
      fail(line_no_, std::to_string(inits.size()) + " states are labelled init", "label exactly one state init");
    // The init state with one action that nothing enters only spreads the start distribution
    // (PRISM's exports begin so): it is dropped, and its successors are the initial states.
    const State& init = states_[inits[0]];
    bool entered = false;
    for (const auto& s : states_)
      for (const auto& c : s.choices)
        for (const auto& [u, v] : c.targets) entered = entered || u == init.id;
    const bool spread = init.choices.size() == 1 && !entered;
    ObserveActPomdp p;
    p.file = file_;
    p.observe_first = true;
    std::vector<long> kept;
    for (const auto& s : states_)
      if (!(spread && s.id == init.id)) kept.push_back(s.id);
    std::map<long, int> at;
    for (long id : kept) at[id] = static_cast<int>(p.states.size()), p.states.push_back(std::to_string(id));
    std::set<long> observations;
    for (long id : kept) observations.insert(states_[index_[id]].observation);
    std::map<long, int> obs_index;
    for (long o : observations) obs_index[o] = static_cast<int>(p.observations.size()), p.observations.push_back(std::to_string(o));
    for (long id : kept)
      for (const auto& c : states_[index_[id]].choices)
        if (std::find(p.actions.begin(), p.actions.end(), c.action) == p.actions.end()) p.actions.push_back(c.action);
    // the dense tables the mapping holds (about 94 bytes a rational): refused past 1e7 entries, as
    // the .pomdp reader, rather than allocating gigabytes for a file of 20000 sparse states
    const double n = static_cast<double>(p.states.size()), a = static_cast<double>(p.actions.size()),
                 z = static_cast<double>(p.observations.size());
    if (a * n * (n + z) > importers::kMaxEntries)
      fail(line_no_, std::to_string(p.states.size()) + " states, " + std::to_string(p.actions.size()) + " actions and " +
                         std::to_string(p.observations.size()) + " observations: " +
                         std::to_string(static_cast<long long>(a * n * (n + z))) +
                         " probabilities, more than the importer holds (1e7, about 1 GB)",
           "import a smaller model");
    p.resize();
    p.start.assign(p.states.size(), Rational(0));
    if (spread) {
      for (const auto& [u, v] : init.choices[0].targets) p.start[at.at(u)] = v;
      p.start_at = init.choices[0].at;
      report_.notes.push_back("state " + std::to_string(init.id) + " (init, one action '" + init.choices[0].action +
                              "', entered by no transition) only spreads the start: its successors are the initial states");
    } else {
      p.start[at.at(init.id)] = 1;
      p.start_at = init.at;
      report_.notes.push_back("one initial state (" + std::to_string(init.id) + "): H(S0|Y) is 0 for every policy");
    }
    fill_tables(p, kept, at, obs_index, spread, init.id);
    return p;
  }

  // The counts the header declares, every state's actions and every target defined.
  void check_structure() const {
    if (declared_states_ >= 0 && declared_states_ != static_cast<long>(states_.size()))
      fail(line_no_, "@nr_states says " + std::to_string(declared_states_) + " states, the file lists " + std::to_string(states_.size()),
           "the file is truncated, or fix @nr_states");
    long choices = 0;
    for (const auto& s : states_) {
      if (s.choices.empty()) fail(s.at.line, "state " + std::to_string(s.id) + " offers no action", "give it one (a self-loop if it is absorbing)");
      for (const auto& c : s.choices) {
        if (c.targets.empty()) fail(c.at.line, "action '" + c.action + "' of state " + std::to_string(s.id) + " has no transitions", "give its targets");
        for (const auto& [u, v] : c.targets)
          if (!index_.count(u)) fail(c.at.line, "action '" + c.action + "' of state " + std::to_string(s.id) + " goes to state " + std::to_string(u) + ", which the file does not define", "define the state, or fix the target");
        ++choices;
      }
    }
    if (declared_choices_ >= 0 && declared_choices_ != choices)
      fail(line_no_, "@nr_choices says " + std::to_string(declared_choices_) + ", the file has " + std::to_string(choices), "the file is truncated, or fix @nr_choices");
  }

  // T and O of the kept states, by action; an action a state does not offer is a self-loop
  // there (noted), or refused with {missing_actions refuse}.
  void fill_tables(ObserveActPomdp& p, const std::vector<long>& kept, const std::map<long, int>& at,
                   const std::map<long, int>& obs_index, bool spread, long init_id) {
    std::map<std::string, std::vector<long>> missing;
    for (long id : kept) {
      const State& s = states_[index_.at(id)];
      const int k = at.at(id);
      for (int a = 0; a < static_cast<int>(p.actions.size()); ++a) {
        const int z = obs_index.at(s.observation);
        p.o[a][k][z] = 1;
        p.o_at[a][k] = s.at;
        auto c = std::find_if(s.choices.begin(), s.choices.end(), [&](const Choice& x) { return x.action == p.actions[a]; });
        if (c == s.choices.end()) {
          if (options_.missing_actions == "refuse")
            fail(s.at.line, "state " + std::to_string(id) + " does not offer action '" + p.actions[a] + "', which other states offer",
                 "apx needs every action in every state: drop {missing_actions refuse} to make it a self-loop there");
          missing[p.actions[a]].push_back(id);
          p.t[a][k][k] = 1;
          p.t_at[a][k] = s.at;
          continue;
        }
        for (const auto& [u, v] : c->targets) {
          if (spread && u == init_id) continue;  // cannot happen: nothing enters it
          p.t[a][k][at.at(u)] = v;
        }
        p.t_at[a][k] = c->at;
      }
    }
    for (const auto& [action, ids] : missing) {
      std::string list;
      for (std::size_t k = 0; k < ids.size() && k < 6; ++k) list += (k ? ", " : "") + std::to_string(ids[k]);
      if (ids.size() > 6) list += ", ...";
      report_.notes.push_back(std::to_string(ids.size()) + (ids.size() == 1 ? " state does not" : " states do not") +
                              " offer action '" + action + "' (" + list +
                              "): there apx makes it a self-loop ({missing_actions refuse} refuses instead)");
    }
  }

  const std::string& text_;
  std::string file_;
  const ImportOptions& options_;
  NumberReader numbers_;
  ImportReport& report_;
  std::size_t pos_ = 0;
  int line_no_ = 0;
  std::string type_;
  long declared_states_ = -1, declared_choices_ = -1;
  std::vector<State> states_;
  std::map<long, std::size_t> index_;
  std::map<std::string, std::string> placeholders_;
  std::vector<int> first_column_;  // [line]: the column of its first word
};
}  // namespace

Model import_drn_text(const std::string& text, const std::string& file, const ImportOptions& options, ImportReport& report) {
  ObserveActPomdp p = DrnParser(text, file, options, report).parse();
  return importers::finish(p, options, report);
}

Model import_drn(const std::string& file, const ImportOptions& options, ImportReport& report) {
  return import_drn_text(read_text_file(file, "DRN"), file, options, report);
}

}  // namespace apx

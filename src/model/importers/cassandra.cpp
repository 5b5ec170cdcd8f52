// Cassandra's .pomdp format (pomdp-solve's pomdp-file-spec and pomdp-file-grammar): the
// preamble (discount, values, states, actions, observations: a count or a name list), the
// optional start (a vector, a state, uniform, include:/exclude: lists), then T:, O: and R:
// specifications in entry, row and matrix forms with `*` wildcards, later ones overriding
// earlier ones. R:, discount: and values: are read past and ignored (apx has no rewards).
#include <algorithm>
#include <cctype>

#include "apx/common/error.hpp"
#include "observe_act.hpp"

namespace apx {

namespace {
using importers::NumberReader;
using importers::ObserveActPomdp;
using importers::Where;

struct Token {
  std::string text;
  Where at;
};

constexpr std::size_t kMaxNames = 100000;

// Whitespace-separated words, with ':' a token of its own; '#' starts a comment.
std::vector<Token> tokenize(const std::string& text, const std::string& file) {
  std::vector<Token> out;
  int line = 1, column = 1;
  std::size_t i = 0;
  while (i < text.size()) {
    const unsigned char c = static_cast<unsigned char>(text[i]);
    if (c == '\n') {
      ++line, column = 1, ++i;
    } else if (c == '#') {
      while (i < text.size() && text[i] != '\n') ++i;
    } else if (std::isspace(c)) {
      ++column, ++i;
    } else if (c == ':') {
      out.push_back({":", {line, column}});
      ++column, ++i;
    } else if (c < 0x20 || c == 0x7f) {
      throw InputError(file, Where{line, column}.text(), "a control character (byte " + std::to_string(c) + ")",
                       "this does not look like a text .pomdp file");
    } else {
      Token t{"", {line, column}};
      while (i < text.size() && text[i] != ':' && text[i] != '#' &&
             !std::isspace(static_cast<unsigned char>(text[i])) && static_cast<unsigned char>(text[i]) >= 0x20) {
        t.text += text[i++];
        ++column;
      }
      out.push_back(std::move(t));
    }
  }
  return out;
}

bool is_number(const std::string& s) {
  if (s.empty()) return false;
  const char c = s[0];
  return std::isdigit(static_cast<unsigned char>(c)) || ((c == '.' || c == '-' || c == '+') && s.size() > 1);
}
bool is_integer(const std::string& s) {
  return !s.empty() && std::all_of(s.begin(), s.end(), [](char c) { return std::isdigit(static_cast<unsigned char>(c)); });
}

class Parser {
 public:
  Parser(const std::string& text, const std::string& file, ImportReport& report)
      : file_(file), tokens_(tokenize(text, file)), numbers_(file), report_(report) {}

  ObserveActPomdp parse() {
    p_.file = file_;
    preamble();
    // a DRN file given to this reader begins with Storm's // comments or @type
    const bool drn = !tokens_.empty() && (tokens_[0].text.rfind("//", 0) == 0 || tokens_[0].text.rfind("@", 0) == 0);
    if (p_.states.empty())
      fail(here(), "the preamble has no states: line",
           drn ? "this looks like a Storm DRN file (it begins with " + excerpt(tokens_[0].text) +
                     "): read it with the DRN importer (apx import drn)"
               : "begin the file with states:, actions: and observations:");
    if (p_.actions.empty()) fail(here(), "the preamble has no actions: line", "add actions: N or actions: a b c");
    if (p_.observations.empty()) fail(here(), "the preamble has no observations: line", "add observations: N or a name list");
    const double n = static_cast<double>(p_.states.size()), a = static_cast<double>(p_.actions.size()),
                 z = static_cast<double>(p_.observations.size());
    if (a * n * (n + z) > importers::kMaxEntries)
      fail(here(), "the preamble declares " + std::to_string(p_.states.size()) + " states, " +
                       std::to_string(p_.actions.size()) + " actions and " + std::to_string(p_.observations.size()) +
                       " observations: " + std::to_string(static_cast<long long>(a * n * (n + z))) +
                       " probabilities, more than the importer holds (1e7, about 1 GB)",
           "import a smaller model");
    p_.resize();
    p_.start.assign(p_.states.size(), Rational(1, static_cast<long>(p_.states.size())));
    bool start_given = false;
    if (peek_is("start")) {
      start();
      start_given = true;
    }
    if (!start_given) report_.notes.push_back("no start: line: the start is uniform over the " +
                                              std::to_string(p_.states.size()) + " states (the format's default)");
    bool rewards = false;
    while (i_ < tokens_.size()) {
      const Token& t = tokens_[i_];
      if ((t.text == "T" || t.text == "O") && next_is_colon()) {
        i_ += 2;
        probabilities(t.at, t.text == "T");
      } else if (t.text == "R" && next_is_colon()) {
        rewards = true;
        skip_reward();
      } else if (t.text == "start" || t.text == "states" || t.text == "actions" || t.text == "observations" ||
                 t.text == "discount" || t.text == "values") {
        fail(t.at, "'" + t.text + "' after the T:/O:/R: specifications", "the preamble and start: come first");
      } else {
        fail(t.at, "expected T:, O: or R:, found '" + excerpt(t.text) + "'" +
                       (is_number(t.text) ? " (a number past the end of a row or matrix: do the counts of the "
                                            "preamble match the rows?)"
                                          : ""),
             "check the line; a specification is T: ..., O: ... or R: ...");
      }
    }
    if (rewards) report_.notes.push_back("R: lines read and ignored (apx computes entropies, not rewards)");
    return std::move(p_);
  }

 private:
  [[noreturn]] void fail(const Where& at, const std::string& what, const std::string& fix) const {
    throw InputError(file_, at.text(), what, fix);
  }
  Where here() const {
    if (i_ < tokens_.size()) return tokens_[i_].at;
    return tokens_.empty() ? Where{1, 1} : Where{tokens_.back().at.line, 0};
  }
  bool peek_is(const std::string& s) const { return i_ < tokens_.size() && tokens_[i_].text == s; }
  bool next_is_colon() const { return i_ + 1 < tokens_.size() && tokens_[i_ + 1].text == ":"; }
  const Token& take(const std::string& what) {
    if (i_ >= tokens_.size()) fail(here(), "the file ends where " + what + " was expected", "complete the line");
    return tokens_[i_++];
  }
  void colon(const std::string& after) {
    const Token& t = take("':'");
    if (t.text != ":") fail(t.at, "expected ':' after " + after + ", found '" + excerpt(t.text) + "'", "write " + after + ": ...");
  }
  // a token that starts a new line's specification (so a name list or a row ends before it)
  bool at_keyword() const {
    if (i_ >= tokens_.size()) return true;
    const std::string& s = tokens_[i_].text;
    if (s == "start" && i_ + 1 < tokens_.size() &&
        (tokens_[i_ + 1].text == ":" || tokens_[i_ + 1].text == "include" || tokens_[i_ + 1].text == "exclude"))
      return true;
    return (s == "discount" || s == "values" || s == "states" || s == "actions" || s == "observations" || s == "T" ||
            s == "O" || s == "R") &&
           next_is_colon();
  }

  void preamble() {
    while (i_ < tokens_.size()) {
      const Token& t = tokens_[i_];
      if (!next_is_colon()) return;
      if (t.text == "discount") {
        i_ += 2;
        const Token& v = take("the discount");
        if (!is_number(v.text)) fail(v.at, "expected a number after discount:, found '" + excerpt(v.text) + "'", "write discount: 0.95");
        report_.notes.push_back("discount: " + v.text + " read and ignored (apx's horizon is finite: --horizon)");
      } else if (t.text == "values") {
        i_ += 2;
        // pomdp-solve's grammar has reward and cost; POMDPFiles.jl also reads rewards and costs
        const Token& v = take("reward or cost");
        if (v.text != "reward" && v.text != "rewards" && v.text != "cost" && v.text != "costs")
          fail(v.at, "expected reward, rewards, cost or costs after values:, found '" + excerpt(v.text) + "'",
               "write values: reward");
        report_.notes.push_back("values: " + v.text + " read and ignored (apx computes entropies, not rewards)");
      } else if (t.text == "states" || t.text == "actions" || t.text == "observations") {
        i_ += 2;
        names(t, t.text == "states" ? p_.states : t.text == "actions" ? p_.actions : p_.observations);
      } else {
        return;
      }
    }
  }

  void names(const Token& keyword, std::vector<std::string>& out) {
    if (!out.empty()) fail(keyword.at, keyword.text + ": given twice", "give each list once");
    if (i_ < tokens_.size() && is_integer(tokens_[i_].text)) {
      const Token& n = tokens_[i_++];
      if (n.text.size() > 6 || std::stol(n.text) < 1 || std::stol(n.text) > static_cast<long>(kMaxNames))
        fail(n.at, keyword.text + ": " + excerpt(n.text) + " is not a count from 1 to 100000", "give a positive count");
      for (long k = 0; k < std::stol(n.text); ++k) out.push_back(std::to_string(k));
      return;
    }
    while (!at_keyword()) {
      const Token& n = tokens_[i_++];
      if (std::isdigit(static_cast<unsigned char>(n.text[0])))
        fail(n.at, "the name '" + excerpt(n.text) + "' in the " + keyword.text + ": list begins with a digit",
             "names cannot begin with a digit; give a count or rename");
      if (n.text == "*") fail(n.at, "'*' cannot be a name", "rename it");
      if (std::find(out.begin(), out.end(), n.text) != out.end())
        fail(n.at, "the name '" + excerpt(n.text) + "' appears twice in the " + keyword.text + ": list", "names are distinct");
      if (out.size() >= kMaxNames) fail(n.at, "more than 100000 names", "import a smaller model");
      out.push_back(n.text);
    }
    if (out.empty()) fail(keyword.at, keyword.text + ": lists nothing", "give a count or the names");
  }

  // A state, action or observation reference: a name, a number, or '*' (every one).
  std::vector<int> reference(const std::vector<std::string>& all, const std::string& kind) {
    const Token& t = take("a " + kind);
    std::vector<int> out;
    if (t.text == "*") {
      for (int k = 0; k < static_cast<int>(all.size()); ++k) out.push_back(k);
      return out;
    }
    if (is_integer(t.text)) {
      if (t.text.size() > 9 || std::stol(t.text) >= static_cast<long>(all.size()))
        fail(t.at, "the " + kind + " number " + excerpt(t.text) + " is out of range (there are " +
                       std::to_string(all.size()) + ", numbered from 0)",
             "use a number from 0 to " + std::to_string(all.size() - 1));
      return {std::stoi(t.text)};
    }
    auto it = std::find(all.begin(), all.end(), t.text);
    if (it == all.end()) {
      std::string known;
      for (std::size_t k = 0; k < all.size() && k < 8; ++k) known += (k ? ", " : "") + all[k];
      if (all.size() > 8) known += ", ...";
      fail(t.at, "unknown " + kind + " '" + excerpt(t.text) + "'", "the " + kind + "s are " + known);
    }
    return {static_cast<int>(it - all.begin())};
  }

  Rational probability(const std::string& what) {
    const Token& t = take(what);
    if (!is_number(t.text)) fail(t.at, "expected " + what + " (a probability), found '" + excerpt(t.text) + "'", "give the number");
    return numbers_.probability(t.text, t.at, what);
  }
  // n probabilities, or `uniform` (1/n each), or (allow_identity) `identity` of side `side`.
  // at[k] is where number k was (the spec's place for uniform and identity).
  std::vector<Rational> row_values(std::size_t n, std::size_t side, bool allow_identity, const std::string& what,
                                   const Where& spec, std::vector<Where>* at = nullptr) {
    std::vector<Rational> v;
    if (at) at->assign(n, spec);
    if (peek_is("uniform")) {
      ++i_;
      return std::vector<Rational>(n, Rational(1, static_cast<long>(side)));
    }
    if (peek_is("identity")) {
      if (!allow_identity) fail(tokens_[i_].at, "'identity' is for T: matrices only", "give the rows");
      ++i_;
      for (std::size_t k = 0; k < n; ++k) v.push_back(k / side == k % side ? Rational(1) : Rational(0));
      return v;
    }
    while (v.size() < n) {
      if (i_ >= tokens_.size() || !is_number(tokens_[i_].text))
        fail(spec, what + " expects " + std::to_string(n) + " probabilities" +
                       (allow_identity ? ", 'uniform' or 'identity'" : " or 'uniform'") + " after it; found " +
                       std::to_string(v.size()) +
                       (i_ < tokens_.size() ? " before '" + excerpt(tokens_[i_].text) + "' at " + tokens_[i_].at.text()
                                            : " before the end of the file"),
             "give the whole row or matrix, or remove the line");
      if (at) (*at)[v.size()] = tokens_[i_].at;
      v.push_back(probability("a probability of " + what));
    }
    return v;
  }

  void start() {
    const Token& kw = tokens_[i_++];
    p_.start_at = kw.at;
    const std::size_t N = p_.states.size();
    if (peek_is("include") || peek_is("exclude")) {
      const bool include = tokens_[i_++].text == "include";
      colon("start " + std::string(include ? "include" : "exclude"));
      std::vector<bool> listed(N, false);
      int count = 0;
      while (!at_keyword()) {
        for (int s : reference(p_.states, "state")) listed[s] = true;
        ++count;
      }
      if (count == 0) fail(kw.at, "start " + std::string(include ? "include" : "exclude") + ": lists no state", "list states");
      long chosen = 0;
      for (std::size_t s = 0; s < N; ++s) chosen += listed[s] == include ? 1 : 0;
      if (chosen == 0) fail(kw.at, "start exclude: excludes every state", "leave a state out of the list");
      for (std::size_t s = 0; s < N; ++s) p_.start[s] = listed[s] == include ? Rational(1, chosen) : Rational(0);
      return;
    }
    colon("start");
    if (peek_is("uniform")) {
      ++i_;
      return;
    }
    // one state by name or number, unless N numbers follow (a vector)
    std::size_t numbers = 0;
    while (i_ + numbers < tokens_.size() && is_number(tokens_[i_ + numbers].text)) ++numbers;
    if (numbers == 0 || (numbers == 1 && N > 1 && is_integer(tokens_[i_].text))) {
      const int s = reference(p_.states, "state")[0];
      std::fill(p_.start.begin(), p_.start.end(), Rational(0));
      p_.start[static_cast<std::size_t>(s)] = 1;
      return;
    }
    if (numbers != N)
      fail(kw.at, "start: gives " + std::to_string(numbers) + " probabilities for " + std::to_string(N) + " states",
           "give one per state, a state, uniform, or include:/exclude: lists");
    p_.start = row_values(N, N, false, "start:", kw.at);
  }

  // T: and O: share their forms: [a][row][column] with rows over states and columns over states
  // (T, where `identity` is allowed) or observations (O).
  void probabilities(const Where& spec, bool transitions) {
    auto& table = transitions ? p_.t : p_.o;
    auto& places = transitions ? p_.t_at : p_.o_at;
    const std::vector<std::string>& columns = transitions ? p_.states : p_.observations;
    const std::string kw = transitions ? "T:" : "O:";
    const std::size_t N = p_.states.size(), C = columns.size();
    auto actions = reference(p_.actions, "action");
    if (peek_is(":")) {
      ++i_;
      auto rows = reference(p_.states, "state");
      if (peek_is(":")) {
        ++i_;
        auto cols = reference(columns, transitions ? "state" : "observation");
        if (peek_is(":")) ++i_;  // "T: a : s : s' : p", as many published files write it
        Rational v = probability(kw + " entry");
        for (int a : actions)
          for (int r : rows) {
            for (int c : cols) table[a][r][c] = v;
            places[a][r] = spec;
          }
        return;
      }
      std::vector<Where> at;
      auto row = row_values(C, C, false, "the " + kw + " row", spec, &at);
      for (int a : actions)
        for (int r : rows) table[a][r] = row, places[a][r] = at[0];
      return;
    }
    std::vector<Where> at;
    auto matrix = row_values(N * C, C, transitions, "the " + kw + " matrix", spec, &at);
    for (int a : actions)
      for (std::size_t r = 0; r < N; ++r) {
        table[a][r].assign(matrix.begin() + static_cast<long>(r * C), matrix.begin() + static_cast<long>((r + 1) * C));
        places[a][r] = at[r * C];  // the row's own line
      }
  }

  // R: <references and colons> then numbers, up to the next specification; nothing is kept.
  void skip_reward() {
    i_ += 2;
    while (!at_keyword()) ++i_;
  }

  std::string file_;
  std::vector<Token> tokens_;
  std::size_t i_ = 0;
  NumberReader numbers_;
  ImportReport& report_;
  ObserveActPomdp p_;
};

}  // namespace

Model import_cassandra_text(const std::string& text, const std::string& file, const ImportOptions& options,
                            ImportReport& report) {
  ObserveActPomdp p = Parser(text, file, report).parse();
  return importers::finish(p, options, report);
}

Model import_cassandra(const std::string& file, const ImportOptions& options, ImportReport& report) {
  return import_cassandra_text(read_text_file(file, ".pomdp"), file, options, report);
}

}  // namespace apx

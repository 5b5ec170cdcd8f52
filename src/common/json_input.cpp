#include "apx/common/json_input.hpp"

#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include "apx/common/error.hpp"

namespace apx {

namespace {

// A JSON number is stored as a string holding its literal text behind this marker, so that
// it is read exactly later and can still be told apart from a string.
const char kNumberMark = '\x1e';

// Builds the DOM while tracking the JSON path, so that duplicate keys and syntax errors name
// where they are, and keeps every number as its literal text (never a double).
class PathSax {
 public:
  using json = nlohmann::json;
  PathSax(json& root, std::string file) : root_(root), file_(std::move(file)) {}

  bool null() { return put(json(nullptr)); }
  bool boolean(bool b) { return put(json(b)); }
  bool number_integer(json::number_integer_t v) { return put(json(kNumberMark + std::to_string(v))); }
  bool number_unsigned(json::number_unsigned_t v) { return put(json(kNumberMark + std::to_string(v))); }
  bool number_float(json::number_float_t, const json::string_t& literal) { return put(json(kNumberMark + literal)); }
  bool string(json::string_t& s) { return put(json(std::move(s))); }
  bool binary(json::binary_t&) { return put(json(nullptr)); }
  bool start_object(std::size_t) {
    json* j = place(json::object());
    frames_.push_back(Frame{j, false, 0, "", {}});
    return true;
  }
  bool key(json::string_t& k) {
    Frame& f = frames_.back();
    if (!f.keys.insert(k).second)
      throw InputError(file_, json_child(path(frames_.size() - 1), k), "duplicate key \"" + excerpt(k) + "\"",
                       "give each key once: JSON parsers disagree on which copy wins");
    f.key = k;
    return true;
  }
  bool end_object() {
    frames_.pop_back();
    return true;
  }
  bool start_array(std::size_t) {
    json* j = place(json::array());
    frames_.push_back(Frame{j, true, 0, "", {}});
    return true;
  }
  bool end_array() {
    frames_.pop_back();
    return true;
  }
  bool parse_error(std::size_t, const std::string&, const nlohmann::detail::exception& e) {
    std::string what = e.what();
    auto p = what.find("] ");
    if (p != std::string::npos) what = what.substr(p + 2);
    throw InputError(file_, path(), "not valid JSON: " + excerpt(what, 160), "check the file's syntax");
  }

 private:
  struct Frame {
    json* node;
    bool is_array;
    std::size_t index;
    std::string key;
    std::set<std::string> keys;
  };
  json& root_;
  std::string file_;
  std::vector<Frame> frames_;
  bool have_root_ = false;

  // Where the next value goes; returns the stored node.
  json* place(json&& v) {
    if (frames_.empty()) {
      root_ = std::move(v);
      have_root_ = true;
      return &root_;
    }
    Frame& f = frames_.back();
    if (f.is_array) {
      f.node->push_back(std::move(v));
      ++f.index;
      return &f.node->back();
    }
    json& slot = (*f.node)[f.key];
    slot = std::move(v);
    return &slot;
  }
  bool put(json&& v) {
    place(std::move(v));
    return true;
  }
  // The path of the value being read, through the first `depth` frames (all by default). An
  // enclosing array's index has already moved past the element being read; the innermost
  // array's index is that of the next element.
  std::string path(std::size_t depth = static_cast<std::size_t>(-1)) const {
    std::string p;
    depth = std::min(depth, frames_.size());
    for (std::size_t i = 0; i < depth; ++i) {
      const Frame& f = frames_[i];
      if (f.is_array)
        p = json_child(p, i + 1 < frames_.size() ? f.index - 1 : f.index);
      else if (!f.keys.empty())
        p = json_child(p, f.key);
    }
    return p;
  }
};

}  // namespace

bool is_json_number(const nlohmann::json& v) {
  return v.is_string() && !v.get_ref<const std::string&>().empty() && v.get_ref<const std::string&>()[0] == kNumberMark;
}

std::string literal_text(const nlohmann::json& v) {
  if (!v.is_string()) return v.dump();
  const std::string& s = v.get_ref<const std::string&>();
  return is_json_number(v) ? s.substr(1) : s;
}

nlohmann::json parse_json_text(const std::string& text, const std::string& file) {
  nlohmann::json root;
  PathSax sax(root, file);
  nlohmann::json::sax_parse(text, &sax);
  return root;
}

nlohmann::json read_json_file(const std::string& file) { return parse_json_text(read_text_file(file, "JSON"), file); }

Rational rational_at(const nlohmann::json& v, const std::string& file, const std::string& path) {
  if (!v.is_string())
    throw InputError(file, path, "expected a number written as a string such as \"1/3\" or \"0.25\", found " +
                                     std::string(v.type_name()));
  const std::string text = literal_text(v);
  RationalError why;
  auto q = parse_rational(text, &why);
  if (!q && why == RationalError::TooLarge)
    throw InputError(file, path, "\"" + excerpt(text) + "\" is too large to handle exactly",
                     "use at most " + std::to_string(kMaxRationalChars) + " characters, a decimal exponent within +-" +
                         std::to_string(kMaxDecimalExponent) + ", and at most " + std::to_string(kMaxRationalBits) +
                         " bits in numerator and denominator");
  if (!q)
    throw InputError(file, path, "\"" + excerpt(text) + "\" is not an exact rational",
                     "write an integer, a fraction like \"9/10\" or a decimal like \"0.125\"");
  return *q;
}

void require_distribution(std::vector<Rational>& row, const std::string& file, const std::string& path, bool normalize,
                          const char* sums) {
  Rational sum = 0;
  for (const auto& x : row) sum += x;
  if (sum == 1) return;
  if (!normalize || sum == 0)
    throw InputError(file, path, std::string(sums) + " to " + to_display(sum) + ", not exactly 1",
                     sum == 0 ? "give the row some positive mass" : "correct the row, or pass {normalize} to rescale it");
  warn(escape_braces(file) + ": at " + escape_braces(path) + ": row sums to " + to_display(sum) + " (deviation " +
       to_display(Rational(sum - 1)) + "); renormalised because of {normalize}");
  for (auto& x : row) x /= sum;
}

std::string name_at(const nlohmann::json& v, const std::string& file, const std::string& path) {
  if (!v.is_string() || is_json_number(v))
    throw InputError(file, path, "a name must be a string, found " + std::string(is_json_number(v) ? "a number" : v.type_name()),
                     "quote it: \"" + excerpt(literal_text(v)) + "\"");
  return v.get<std::string>();
}

std::string json_child(const std::string& path, const std::string& key) {
  std::string k;
  for (char c : key) {
    if (c == '~')
      k += "~0";
    else if (c == '/')
      k += "~1";
    else
      k += c;
  }
  return path + "/" + excerpt(k);
}
std::string json_child(const std::string& path, std::size_t index) {
  return path + "/" + std::to_string(index);
}

}  // namespace apx

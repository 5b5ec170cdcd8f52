#include "apx/json_input.hpp"

#include <filesystem>
#include <fstream>
#include <sstream>

#include "apx/error.hpp"

namespace apx {

namespace {
// Builds the DOM like nlohmann's own parser, but keeps every number as its literal text.
struct LiteralNumberSax : nlohmann::detail::json_sax_dom_parser<nlohmann::json> {
  using Base = nlohmann::detail::json_sax_dom_parser<nlohmann::json>;
  explicit LiteralNumberSax(nlohmann::json& root) : Base(root, true) {}
  bool number_integer(number_integer_t v) {
    string_t s = std::to_string(v);
    return Base::string(s);
  }
  bool number_unsigned(number_unsigned_t v) {
    string_t s = std::to_string(v);
    return Base::string(s);
  }
  bool number_float(number_float_t, const string_t& literal) {
    string_t s = literal;
    return Base::string(s);
  }
};
}  // namespace

nlohmann::json parse_json_text(const std::string& text, const std::string& file) {
  nlohmann::json root;
  LiteralNumberSax sax(root);
  try {
    nlohmann::json::sax_parse(text, &sax);
  } catch (const nlohmann::json::exception& e) {
    std::string what = e.what();
    auto p = what.find("] ");
    if (p != std::string::npos) what = what.substr(p + 2);
    throw InputError(file, "", "not valid JSON: " + what, "check the file's syntax");
  }
  return root;
}

nlohmann::json read_json_file(const std::string& file) {
  std::error_code ec;
  if (std::filesystem::is_directory(file, ec)) throw InputError(file, "", "is a directory, not a JSON file", "give the path of a file");
  std::ifstream in(file, std::ios::binary);
  if (!in) throw InputError(file, "", "cannot open the file", "check the path");
  std::ostringstream ss;
  ss << in.rdbuf();
  return parse_json_text(ss.str(), file);
}

Rational rational_at(const nlohmann::json& v, const std::string& file, const std::string& path) {
  if (!v.is_string())
    throw InputError(file, path, "expected a number written as a string such as \"1/3\" or \"0.25\", found " +
                                     std::string(v.type_name()));
  auto q = parse_rational(v.get<std::string>());
  if (!q)
    throw InputError(file, path, "\"" + v.get<std::string>() + "\" is not an exact rational",
                     "write an integer, a fraction like \"9/10\" or a decimal like \"0.125\"");
  return *q;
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
  return path + "/" + k;
}
std::string json_child(const std::string& path, std::size_t index) {
  return path + "/" + std::to_string(index);
}

}  // namespace apx

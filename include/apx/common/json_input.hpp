// Reading JSON so that no number ever passes through binary floating point.
#pragma once
#include <nlohmann/json.hpp>
#include <cstdint>
#include <string>
#include <vector>

#include "apx/common/files.hpp"
#include "apx/numbers/rational.hpp"

namespace apx {

// Parses a JSON file; every JSON number is stored as the string of its literal text,
// so that "0.1" and 0.1 both mean exactly 1/10. Throws InputError on I/O or syntax errors.
nlohmann::json read_json_file(const std::string& file);

nlohmann::json parse_json_text(const std::string& text, const std::string& file);

// A rational at a JSON path: a string or number spelling an exact rational.
Rational rational_at(const nlohmann::json& v, const std::string& file, const std::string& path);
// A row of nonnegative rationals read at a JSON path is a distribution: it sums to exactly 1,
// or, with `normalize`, it is rescaled to 1 with a warning; a row of mass 0 is refused either
// way. `sums` names the row in the error ("row sums", "probabilities sum").
void require_distribution(std::vector<Rational>& row, const std::string& file, const std::string& path, bool normalize,
                          const char* sums);
// A name (state, observation, action) at a JSON path: a string, not a number.
std::string name_at(const nlohmann::json& v, const std::string& file, const std::string& path);

// Whether a value was a JSON number in the file, and the literal text of a number or string.
bool is_json_number(const nlohmann::json& v);
std::string literal_text(const nlohmann::json& v);


// Path helpers: "/transition/a" + "b" -> "/transition/a/b" (RFC 6901 escaping).
std::string json_child(const std::string& path, const std::string& key);
std::string json_child(const std::string& path, std::size_t index);

}  // namespace apx

// Another implementation's H(S0|Y), gradient and Hessian (numbers in floating point, or any
// decimals) against apx's certified enclosures: `apx check-values` and `apx.check_values`.
#pragma once
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "apx/engine/engine.hpp"

namespace apx {

struct CheckValuesOptions {
  int horizon = 0;
  bool log2 = true;
  // Largest absolute error accepted; as a rational, the double's 17-digit decimal.
  double tolerance = 1e-12;
  // Parts the values must contain besides "entropy": "gradient", "hessian".
  std::vector<std::string> require;
  int threads = 2;
};

struct CheckedValue {
  std::string name;   // "H", "dH/dtheta [h] a", "d2H/dtheta [h] a dtheta [h'] b"
  std::string text;   // the value as the values document writes it
  Rational value;
  Enclosure enclosure;
  Rational error;     // distance from the value to the enclosure (0 inside it)
  double ulps = 0;    // the error in units in the last place of the value as a double
  bool outside = false;  // error > tolerance
};

struct ValuesCheck {
  EngineResult result;              // apx's certified values (exact or MPFI, 128 bits)
  std::vector<CheckedValue> values;  // worst first (stable: ties keep the document's order)
  bool pass = true;
};

// Checks the values document `values` (the shape of docs/formats.md's check-values file:
// {"entropy": x, "gradient": [{"history", "action", "value"}], "hessian": [{"row", "col",
// "value"}]}). Every number is read exactly (rational_at). An unknown key, an entry given twice,
// a memory state or action the policy lacks, or a required part that is missing is an
// InputError naming `where` and the JSON path, so that a typo never passes as nothing to check.
ValuesCheck check_values(const Model& m, const Policy& p, const nlohmann::json& values, const std::string& where,
                         const CheckValuesOptions& options);

}  // namespace apx

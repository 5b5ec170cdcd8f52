// The importers' common ground: a POMDP in the files' own timing (act, move, observe the new
// state), its rows checked or repaired as asked, and the exact two-step mapping onto apx-model/1
// described in include/apx/model/importers.hpp.
#pragma once
#include <string>
#include <vector>

#include "apx/model/importers.hpp"
#include "apx/common/json_input.hpp"

namespace apx::importers {

// |A| |S|^2 + |A| |S| |Z| rationals held while reading, densely (about 94 bytes each, measured):
// 1e7 is about 1 GB. Both readers decide it from the declared sizes, before the body is read: a
// 121-byte .pomdp file declaring 3579 states took 2.4 GB under the old 5e7 (found by fuzzing).
constexpr double kMaxEntries = 1e7;

// A place in the file, for messages: "line 12, column 5".
struct Where {
  int line = 0, column = 0;
  std::string text() const;
};

// The input's numbers, read exactly: ImportOptions::rationalize acts on whole rows (check_rows),
// where the row's own sum is known.
class NumberReader {
 public:
  explicit NumberReader(std::string file) : file_(std::move(file)) {}
  // A probability: a nonnegative decimal or integer (a fraction a/b too).
  Rational probability(const std::string& text, const Where& at, const std::string& what) const;
  const std::string& file() const { return file_; }

 private:
  std::string file_;
};

// q exactly when short, with its three_digits beside it ("1/3000000 (about 3.33e-7)"), else the
// decimal alone, said to be rounded: numbers for people in the report and in messages.
std::string exact_and_about(const Rational& q);

struct ObserveActPomdp {
  std::string file;
  std::vector<std::string> states, actions, observations;
  std::vector<Rational> start;
  Where start_at;  // the start line (a default uniform start has line 0)
  // t[a][s][s'] = T(s'|s, a); o[a][s'][z] = O(z | a, s'): the observation after a moved to s'
  std::vector<std::vector<std::vector<Rational>>> t, o;
  std::vector<std::vector<Where>> t_at, o_at;  // the last line that wrote each row
  // DRN: s_0 is observed before the first action (o does not depend on the action there).
  bool observe_first = false;

  void resize();  // t, o and their places sized from the name lists, zero-filled
};

// Each row sums to exactly 1 as read; or, with ImportOptions::rationalize TOL, its entries become
// the simplest fractions within TOL and, when the file's row is within TOL of a distribution
// (|sum - 1| <= TOL), the remainder 1 - (their sum) goes to the one entry it moves least; or
// (ImportOptions::normalize) the row is divided by its sum. Otherwise an InputError naming the
// row's line, the exact sum and the option that imports the file (computed from every row).
void check_rows(ObserveActPomdp& p, const ImportOptions& options, ImportReport& report);


// The two-step apx model (include/apx/model/importers.hpp), validated by apx's own loader.
Model two_step_model(const ObserveActPomdp& p, ImportReport& report);

// What every importer ends with: check_rows, a note on the timing, two_step_model.
Model finish(ObserveActPomdp& p, const ImportOptions& options, ImportReport& report);

}  // namespace apx::importers

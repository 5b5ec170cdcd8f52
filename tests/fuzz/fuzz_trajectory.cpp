// libFuzzer: a published run as apx crosscheck --trajectory reads it: the policies per iteration
// (JSON, first byte even) or the logged estimates (CSV, first byte odd), for models/memory2.json.
#include "apx/common/json_input.hpp"
#include "apx/sampling/trajectory.hpp"
#include "fuzz_common.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace apx;
  if (size == 0) return 0;
  const std::string text = fuzz::text_of(data + 1, size - 1);
  fuzz::expecting_refusals([&] {
    if (data[0] % 2 == 0) {
      for (const auto& e : trajectory_from_json(parse_json_text(text, "<fuzz>"), "<fuzz>", fuzz::fixed_model()))
        if (e.iteration < 0 || e.policy.n_params() <= 0) fuzz::finding("a trajectory entry that cannot be");
    } else {
      for (const auto& [it, v] : curve_from_text(text, "<fuzz>")) {
        (void)v;
        if (it < 0) fuzz::finding("a negative iteration in the curve");
      }
    }
  });
  return 0;
}

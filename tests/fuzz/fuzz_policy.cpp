// libFuzzer: the apx-policy/1 reader for a fixed model with two actions and two observations
// (models/memory2.json), then a tiny enumeration with the policy read.
#include "apx/common/json_input.hpp"
#include "fuzz_common.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace apx;
  const Model& m = fuzz::fixed_model();
  fuzz::expecting_refusals([&] {
    Policy p = policy_from_json(parse_json_text(fuzz::text_of(data, size), "<fuzz>"), "<fuzz>", m);
    if (p.n_memory() <= 64) fuzz::tiny_enumeration(m, p);
  });
  return 0;
}

// libFuzzer: the apx-model/1 reader (JSON text -> Model), then a tiny enumeration.
#include "apx/common/json_input.hpp"
#include "fuzz_common.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace apx;
  fuzz::expecting_refusals([&] {
    Model m = model_from_json(parse_json_text(fuzz::text_of(data, size), "<fuzz>"), "<fuzz>");
    if (!fuzz::small(m)) return;
    fuzz::tiny_enumeration(m, apx::test::uniform_probabilities(m));
    fuzz::tiny_enumeration(m, zero_logits_policy(m, 1));
  });
  return 0;
}

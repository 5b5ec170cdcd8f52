// libFuzzer: the DRN (Storm's explicit format) importer, then a tiny enumeration.
#include "apx/model/importers.hpp"
#include "fuzz_common.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace apx;
  fuzz::expecting_refusals([&] {
    ImportOptions o;
    o.normalize = size % 2 == 1;
    o.missing_actions = size % 3 == 0 ? "refuse" : "stay";
    ImportReport report;
    Model m = import_drn_text(fuzz::text_of(data, size), "<fuzz>", o, report);
    if (fuzz::small(m)) fuzz::tiny_enumeration(m, apx::test::uniform_probabilities(m));
  });
  return 0;
}

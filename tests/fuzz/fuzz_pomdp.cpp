// libFuzzer: the Cassandra .pomdp importer, then a tiny enumeration of the model it builds.
#include "apx/model/importers.hpp"
#include "fuzz_common.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace apx;
  fuzz::expecting_refusals([&] {
    ImportOptions o;
    o.normalize = size % 2 == 1;  // both the strict reader and the normalising one
    ImportReport report;
    Model m = import_cassandra_text(fuzz::text_of(data, size), "<fuzz>", o, report);
    if (fuzz::small(m)) fuzz::tiny_enumeration(m, apx::test::uniform_probabilities(m));
  });
  return 0;
}

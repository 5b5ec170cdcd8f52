// libFuzzer: the exact number reader (integers, fractions, decimals, exponents, huge and tiny
// literals). A text that parses must print back to the same value, and the rendering helpers
// must hold for it.
#include "apx/numbers/rational.hpp"
#include "fuzz_common.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace apx;
  const std::string text = fuzz::text_of(data, size);
  RationalError why = RationalError::None;
  auto q = parse_rational(text, &why);
  if (!q) {
    if (why == RationalError::None) apx::fuzz::finding("a refusal without a reason");
    return 0;
  }
  if (why != RationalError::None) apx::fuzz::finding("a value with an error set");
  auto back = parse_rational(q->str());
  if (!back || *back != *q) apx::fuzz::finding("str() does not parse back to the value: " + excerpt(text));
  (void)to_display(*q);
  const double d = q->convert_to<double>();
  if (std::isfinite(d)) {
    auto exact = parse_rational(exact_decimal(d));
    if (!exact || exact->convert_to<double>() != d) apx::fuzz::finding("exact_decimal does not give the double back");
  }
  return 0;
}

// libFuzzer target for the .bpt parser: any text gives a whole model or one
// named error, never a crash; an accepted model has finite control points
// and as many as its degrees say.
#include "fuzz_model_check.hpp"

#include <dp/model_io.hpp>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  dp::fuzz::check_parsed(dp::parse_bpt(dp::fuzz::as_text(data, size), "fuzz.bpt"));
  return 0;
}

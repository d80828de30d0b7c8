// libFuzzer target for the OBJ free-form surface parser: as fuzz_model_bpt.
#include "fuzz_model_check.hpp"

#include <dp/model_io.hpp>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  dp::fuzz::check_parsed(dp::parse_obj(dp::fuzz::as_text(data, size), "fuzz.obj"));
  return 0;
}

// libFuzzer target for the STL reader: any input is parsed or refused, never
// crashes; a parsed set passes check_point_set().
#include "fuzz_point_set_check.hpp"

#include <string_view>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view bytes(reinterpret_cast<const char*>(data), size);
  return check_point_set(dp::parse_stl(bytes, "fuzz.stl"));
}

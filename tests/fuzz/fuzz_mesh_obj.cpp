// libFuzzer target for the OBJ polygon mesh reader: any input is parsed or
// refused, never crashes; a parsed set passes check_point_set(), and the
// mesh/free-form classifier runs on the same bytes.
#include "fuzz_point_set_check.hpp"

#include <string_view>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view bytes(reinterpret_cast<const char*>(data), size);
  (void)dp::obj_is_polygon_mesh(bytes);
  return check_point_set(dp::parse_obj_mesh(bytes, "fuzz.obj"));
}

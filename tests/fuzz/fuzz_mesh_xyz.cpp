// libFuzzer target for the XYZ reader: any input is parsed or refused, never
// crashes; a parsed set has finite positions and in-range triangle indices.
#include <dp/mesh_io.hpp>

#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <string_view>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view bytes(reinterpret_cast<const char*>(data), size);
  const dp::Result<dp::PointSet> r = dp::parse_xyz(bytes, "fuzz.xyz");
  if (!r.ok()) return 0;
  const dp::PointSet& s = r.value();
  for (const auto& p : s.positions)
    if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z)) std::abort();
  if (!s.normals.empty() && s.normals.size() != s.positions.size()) std::abort();
  for (const auto& t : s.triangles)
    for (std::uint32_t i : t)
      if (i >= s.positions.size()) std::abort();
  return 0;
}

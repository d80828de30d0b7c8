// Polygon faces into triangle fans, indices checked.
#pragma once

#include <dp/point_set.hpp>

#include <cstdint>
#include <string>
#include <vector>

namespace dp::mesh_detail {

// Appends the fan (i0, ik, ik+1) of one polygon to set.triangles. Returns an
// empty string, or what is wrong (fewer than 3 indices, an index out of range).
inline std::string add_polygon(PointSet& set, const std::vector<std::int64_t>& idx) {
  if (idx.size() < 3) return "a face needs at least 3 vertices, got " + std::to_string(idx.size());
  const auto n = static_cast<std::int64_t>(set.positions.size());
  for (std::int64_t i : idx)
    if (i < 0 || i >= n) return "vertex index " + std::to_string(i) + " outside 0.." + std::to_string(n - 1);
  for (std::size_t k = 1; k + 1 < idx.size(); ++k)
    set.triangles.push_back({static_cast<std::uint32_t>(idx[0]), static_cast<std::uint32_t>(idx[k]),
                             static_cast<std::uint32_t>(idx[k + 1])});
  return {};
}

} // namespace dp::mesh_detail

// What every point-set reader's fuzz target checks of a parse: refused, or a
// set with finite positions, one normal per point or none, and triangle
// indices in range. Aborts (a libFuzzer crash) otherwise.
#pragma once

#include <dp/mesh_io.hpp>

#include <cmath>
#include <cstdint>
#include <cstdlib>

inline int check_point_set(const dp::Result<dp::PointSet>& r) {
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

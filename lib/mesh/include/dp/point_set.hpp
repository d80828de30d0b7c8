// A triangle mesh or a point cloud as read from a file: positions, optional
// per-point normals, and triangles (none for a cloud).
#pragma once

#include <glm/vec3.hpp>

#include <array>
#include <cstdint>
#include <vector>

namespace dp {

struct PointSet {
  std::vector<glm::dvec3> positions;  // model units, finite
  std::vector<glm::dvec3> normals;    // empty, or one per position (as the file has them; may be unoriented or zero)
  std::vector<std::array<std::uint32_t, 3>> triangles; // indices into positions; empty for a cloud
  bool is_mesh() const { return !triangles.empty(); }
};

} // namespace dp

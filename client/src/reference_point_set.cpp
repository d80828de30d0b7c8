// A mesh input as its own reference surface.
#include <dp/render/reference_point_set.hpp>

#include <glm/geometric.hpp>

#include <cmath>

namespace dp::render {

Result<ReferenceMesh> reference_from_mesh(const PointSet& mesh, const glm::dvec3& origin) {
  if (!mesh.is_mesh()) return make_error(ErrorCode::invalid_argument, "a point cloud has no reference surface (no triangles)");
  std::vector<glm::dvec3> n(mesh.positions.size(), glm::dvec3(0.0));
  for (const auto& t : mesh.triangles) {
    const glm::dvec3 c = glm::cross(mesh.positions[t[1]] - mesh.positions[t[0]], mesh.positions[t[2]] - mesh.positions[t[0]]);
    for (std::uint32_t v : t) n[v] += c;
  }
  ReferenceMesh out;
  out.vertices.reserve(n.size());
  for (std::size_t i = 0; i < n.size(); ++i) {
    const double len = glm::length(n[i]);
    const glm::dvec3 u = len > 0 && std::isfinite(len) ? n[i] / len : glm::dvec3(0, 0, 1);
    out.vertices.push_back({glm::vec3(mesh.positions[i] - origin), glm::vec3(u)});
  }
  out.indices.reserve(3 * mesh.triangles.size());
  for (const auto& t : mesh.triangles) out.indices.insert(out.indices.end(), t.begin(), t.end());
  return out;
}

} // namespace dp::render

// Mesh vertex normals and PCA normals.
#include "initial_normals.hpp"

#include <Eigen/Dense>
#include <glm/geometric.hpp>

#include <cmath>

namespace dp::mesh_detail {

std::vector<glm::dvec3> mesh_vertex_normals(const PointSet& mesh) {
  std::vector<glm::dvec3> n(mesh.positions.size(), glm::dvec3(0.0));
  for (const auto& t : mesh.triangles) {
    const glm::dvec3& a = mesh.positions[t[0]];
    const glm::dvec3 c = glm::cross(mesh.positions[t[1]] - a, mesh.positions[t[2]] - a);
    for (std::uint32_t v : t) n[v] += c;
  }
  for (glm::dvec3& v : n) {
    const double len = glm::length(v);
    v = len > 0 && std::isfinite(len) ? v / len : glm::dvec3(0.0);
  }
  return n;
}

glm::dvec3 pca_normal(const std::vector<glm::dvec3>& points, const std::vector<Neighbour>& neighbours,
                      const glm::dvec3& p, double support) {
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  double total = 0;
  int weighted = 0;
  for (const Neighbour& nb : neighbours) {
    const double s = 1 - nb.distance2 / (support * support);
    if (!(s > 0)) continue;
    const glm::dvec3 d = points[nb.index] - p;
    const Eigen::Vector3d e(d.x, d.y, d.z);
    cov += s * s * e * e.transpose();
    mean += s * s * e;
    total += s * s;
    ++weighted;
  }
  if (weighted < 3 || !(total > 0)) return glm::dvec3(0.0);
  mean /= total;
  cov = cov / total - mean * mean.transpose();
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(cov);
  if (es.info() != Eigen::Success || !(es.eigenvalues()(1) > 0)) return glm::dvec3(0.0);
  const Eigen::Vector3d v = es.eigenvectors().col(0);
  const glm::dvec3 n(v(0), v(1), v(2));
  const double len = glm::length(n);
  return len > 0 && std::isfinite(len) ? n / len : glm::dvec3(0.0);
}

} // namespace dp::mesh_detail

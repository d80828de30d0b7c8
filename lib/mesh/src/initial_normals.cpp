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
  // The six distinct sums of the symmetric covariance, accumulated as scalars.
  double sxx = 0, sxy = 0, sxz = 0, syy = 0, syz = 0, szz = 0, total = 0;
  glm::dvec3 mean(0.0);
  const double inv_support2 = 1.0 / (support * support);
  int weighted = 0;
  for (const Neighbour& nb : neighbours) {
    const double s = 1 - nb.distance2 * inv_support2;
    if (!(s > 0)) continue;
    const glm::dvec3 d = points[nb.index] - p;
    const double w = s * s;
    const glm::dvec3 wd = w * d;
    sxx += wd.x * d.x, sxy += wd.x * d.y, sxz += wd.x * d.z;
    syy += wd.y * d.y, syz += wd.y * d.z, szz += wd.z * d.z;
    mean += wd;
    total += w;
    ++weighted;
  }
  if (weighted < 3 || !(total > 0)) return glm::dvec3(0.0);
  mean /= total;
  Eigen::Matrix3d cov;
  cov << sxx, sxy, sxz, sxy, syy, syz, sxz, syz, szz;
  const Eigen::Vector3d m(mean.x, mean.y, mean.z);
  cov = cov / total - m * m.transpose();
  // Closed form for 3 x 3: the normal is only the fit's starting axis (the fit
  // refines it), so the direct solver's accuracy is ample.
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es;
  es.computeDirect(cov);
  if (es.info() != Eigen::Success || !(es.eigenvalues()(1) > 0)) return glm::dvec3(0.0);
  const Eigen::Vector3d v = es.eigenvectors().col(0);
  const glm::dvec3 n(v(0), v(1), v(2));
  const double len = glm::length(n);
  return len > 0 && std::isfinite(len) ? n / len : glm::dvec3(0.0);
}

} // namespace dp::mesh_detail

// The shading error of a hierarchy node (hierarchy.hpp): how far the normals
// its DPs shade with stray from the true surface's, and that as a length the
// selection can hold against its pixel threshold.
#include <dp/hierarchy.hpp>

#include <glm/geometric.hpp>

#include <algorithm>
#include <cmath>

namespace dp {

float shading_normal_error(const DifferentialPoint& dp, const SurfaceSample& y) {
  const glm::vec3 d = y.position - dp.position;
  const glm::vec3 n = model_normal(dp, glm::dot(d, dp.dir_u), glm::dot(d, dp.dir_v));
  const float c = std::clamp(glm::dot(n, glm::normalize(y.normal)), -1.0f, 1.0f);
  return std::acos(c);
}

float shading_error_length(std::span<const DifferentialPoint> dps, float normal_error, const HierarchyParams& params) {
  if (!(params.normal_error_reference > 0.0) || dps.empty() || !(double(normal_error) > params.normal_error_reference))
    return 0.0f;
  double squares = 0;
  for (const DifferentialPoint& dp : dps) {
    const double l = std::max(dp.lambda_u, dp.lambda_v);
    squares += l * l;
  }
  return float(std::sqrt(squares / double(dps.size())));
}

} // namespace dp

#include <dp/differential_point.hpp>

#include <glm/geometric.hpp>

#include <algorithm>
#include <cmath>
#include <cstring>

namespace dp {

bool is_finite(const DifferentialPoint& dp) {
  const float* f = &dp.position.x;
  // position, normal, dir_u, dir_v, k_u, k_v, lambda_u, lambda_v: 16 contiguous floats.
  for (int i = 0; i < 16; ++i)
    if (!std::isfinite(f[i])) return false;
  return true;
}

HalfWidths::HalfWidths(double epsilon, double delta_) : a(std::sqrt(2.0 * epsilon - epsilon * epsilon)), delta(delta_) {}

float half_width(float curvature, double epsilon, double delta) { return HalfWidths(epsilon, delta)(curvature); }

double arcsin_ratio(double x) {
  x = std::clamp(x, -1.0, 1.0);
  const double x2 = x * x;
  if (std::fabs(x) < 1e-4) return 1.0 + x2 / 6.0 + 3.0 * x2 * x2 / 40.0;
  return std::asin(x) / x;
}

glm::dvec3 map_normal(double U, double V, double rho) {
  const double d = std::sqrt(U * U + V * V);
  if (!(d > 0.0)) return {0.0, 0.0, 1.0};
  const double w = (U * U + rho * V * V) / d;
  const double a = arcsin_ratio(w);
  return glm::normalize(glm::dvec3(-a * U, -a * rho * V, 1.0));
}

glm::vec3 model_normal(const DifferentialPoint& dp, float u, float v) {
  const double k_u = dp.k_u;
  const bool flat = std::fabs(k_u) * std::max(dp.lambda_u, dp.lambda_v) < 1e-6;
  if (flat) return dp.normal;
  const double rho = std::clamp(double(dp.k_v) / k_u, -1.0, 1.0);
  const glm::dvec3 n = map_normal(k_u * u, k_u * v, rho);
  return glm::vec3(glm::normalize(n.x * glm::dvec3(dp.dir_u) + n.y * glm::dvec3(dp.dir_v) + n.z * glm::dvec3(dp.normal)));
}

int clip_code_for(float extent, float lambda) {
  if (!(lambda > 0.0f) || !(extent < lambda)) return 0;
  if (!(extent > 0.0f)) return k_clip_steps;
  // floor: the extent kept is never shorter than asked, so a clipped side
  // still reaches the edge; the check below guards float rounding.
  int code = int(std::floor(double(k_clip_steps) * (1.0 - double(extent) / double(lambda))));
  code = std::clamp(code, 0, k_clip_steps);
  while (code > 0 && lambda * float(k_clip_steps - code) / float(k_clip_steps) < extent) --code;
  return code;
}

bool bitwise_equal(const DifferentialPoint& a, const DifferentialPoint& b) {
  return std::memcmp(&a, &b, sizeof(DifferentialPoint)) == 0;
}

} // namespace dp

#include <dp/differential_point.hpp>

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

float half_width(float curvature, double epsilon, double delta) {
  const double a = std::sqrt(2.0 * epsilon - epsilon * epsilon);
  const double k = std::fabs(double(curvature));
  return float(k * delta <= a ? delta : a / k);
}

bool bitwise_equal(const DifferentialPoint& a, const DifferentialPoint& b) {
  return std::memcmp(&a, &b, sizeof(DifferentialPoint)) == 0;
}

} // namespace dp

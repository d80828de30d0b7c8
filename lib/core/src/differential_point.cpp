#include <dp/differential_point.hpp>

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

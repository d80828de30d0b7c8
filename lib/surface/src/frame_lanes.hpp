// The differential geometry of k_lanes regular points at once: what
// frame_from_derivatives (geometry.hpp) computes, operation for operation and
// so bit for bit, then rounded to a DP's float32 fields. Branch-free, in
// loops over the lanes that the compiler vectorises. A lane it cannot finish
// (a singular or non-finite point, or a value past float32) is marked, and
// the caller takes that point through the scalar path. Internal to dp::surface.
#pragma once

#include "cell_grid.hpp"

#include <cmath>

namespace dp::detail {

// frame_from_derivatives' thresholds (geometry.hpp): a point is singular where
// |pu x pv| <= k_singular_ratio (|pu|^2 + |pv|^2); its curvatures count as
// equal (an umbilic, frame (e1, e2)) where their half difference is at most
// k_umbilic_ratio times the largest entry of the shape operator.
inline constexpr double k_singular_ratio = 1e-10;
inline constexpr double k_umbilic_ratio = 1e-9;

struct FrameLanes {
  // A DP's fields (geometry.hpp's conventions), float32, for orientation +1.
  float position[3][k_lanes], normal[3][k_lanes], dir_u[3][k_lanes], dir_v[3][k_lanes];
  float k_u[k_lanes], k_v[k_lanes];
  // p . (pu x pv): the divergence theorem's integrand for 3 x the signed volume.
  double volume[k_lanes];
  // 0 where the lane's fields are final and finite; NaN where the lane needs
  // the scalar path (frame_from_derivatives would refuse it, or a field
  // overflows float32).
  double check[k_lanes];
};

void frame_lanes(const DerivativeLanes& d, FrameLanes& out);

// A DP's k_v from the float32 curvatures: float rounding can make |k_v|
// exceed |k_u| for nearly equal magnitudes; clamped so |k_u| >= |k_v| exactly.
inline float ordered_k_v(float k_u, float k_v) {
  return std::fabs(k_v) > std::fabs(k_u) ? std::copysign(std::fabs(k_u), k_v) : k_v;
}

} // namespace dp::detail

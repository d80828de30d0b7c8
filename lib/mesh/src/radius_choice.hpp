// The neighbourhood radius from the data: a pilot of fits on a subsample
// measures the noise and the curvature, and the radius balances the fit's
// bias (growing as radius^2) against its noise (falling as radius^-3).
#pragma once

#include "point_index.hpp"

#include <vector>

namespace dp::mesh_detail {

struct RadiusChoice {
  double spacings = 0; // the radius in sample spacings
  double noise = 0;    // median weighted RMS residual of the pilot fits, model units
  double curvature = 0; // 90th percentile of the pilot's |k_u|, 1 / model units
};

// Smallest radius in spacings: a quadric needs about 12 neighbours.
inline constexpr double k_min_radius_spacings = 3.0;
inline constexpr double k_max_radius_spacings = 20.0;

// The radius for points with the given spacing (> 0): starting at
// k_min_radius_spacings, up to three pilot rounds on 250 to 1000 points,
// their fits on `threads` threads (the result does not depend on it).
RadiusChoice choose_radius(const std::vector<glm::dvec3>& points, const PointIndex& index, double spacing, int degree,
                           int threads);

} // namespace dp::mesh_detail

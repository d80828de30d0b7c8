// A weighted polynomial height field z = f(x, y) fitted over a neighbourhood
// in a local frame, and the differential geometry of the fit at the origin.
#pragma once

#include "point_index.hpp"

#include <dp/geometry.hpp>

#include <vector>

namespace dp::mesh_detail {

// Fits f of the given degree (2 or 3) to the neighbours of point p, in the
// frame whose height axis is the unit vector axis, with weights
// (1 - d^2 / support^2)^2 (support > every neighbour's distance). Returns
// false (frame untouched) when the fit is not determined: fewer weighted
// neighbours than coefficients, or a non-finite result. On success the frame
// has the fit's normal (on the side of axis), principal curvatures and
// directions, at position p. residual, when given, receives the weighted RMS
// height residual of the fit (model units).
bool jet_frame(const std::vector<glm::dvec3>& points, const std::vector<Neighbour>& neighbours, const glm::dvec3& p,
               const glm::dvec3& axis, double support, int degree, SurfaceFrame& frame, double* residual = nullptr);

// Two unit vectors completing the unit vector n to a right-handed frame (t1 x t2 = n).
void tangent_basis(const glm::dvec3& n, glm::dvec3& t1, glm::dvec3& t2);

} // namespace dp::mesh_detail

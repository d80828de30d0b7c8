// Differential geometry of a parametric surface at one point: unit normal,
// principal curvatures and principal directions, from the first and second
// fundamental forms, in double precision.
//
// Conventions (docs/dp-method.md, section 1):
//  - A curvature is positive when the surface bends toward +normal, so a
//    sphere with outward normals has k = -1/R.
//  - |k_u| >= |k_v| (ordered by magnitude, not by signed value).
//  - (dir_u, dir_v, normal) is a right-handed orthonormal frame: dir_u x dir_v = normal.
//  - orientation +1 takes normal along pu x pv, -1 along pv x pu; the curvature
//    signs follow the chosen normal.
#pragma once

#include <dp/differential_point.hpp>
#include <dp/patch.hpp>

#include <glm/vec3.hpp>

namespace dp {

struct SurfaceFrame {
  glm::dvec3 position{0.0};
  glm::dvec3 normal{0.0, 0.0, 1.0};
  glm::dvec3 dir_u{1.0, 0.0, 0.0};
  glm::dvec3 dir_v{0.0, 1.0, 0.0};
  double k_u = 0.0, k_v = 0.0;
  // True when (u,v) is a singular point of the parametrisation (a collapsed
  // edge or parallel partials): the normal is the limit normal and the
  // curvature frame is the limit taken from a point just inside the domain.
  bool singular = false;
};

// The frame from derivatives at a regular point. Returns false (frame
// untouched) where the parametrisation is singular: |pu x pv| is below
// 1e-10 * (|pu|^2 + |pv|^2), or any value is not finite.
bool frame_from_derivatives(const SurfaceDerivatives& d, int orientation, SurfaceFrame& frame);

// The frame at (u,v) of a patch, robust at singular points: at a collapsed
// edge (pv == 0 along u = const, or pu == 0 along v = const) the normal is the
// exact limit normal (pu x puv or puv x pv, signed toward the domain
// interior); curvatures and directions are taken a tiny parameter step inside
// and re-orthonormalised against that normal. Returns a degenerate error only
// if no finite frame exists anywhere near (u,v).
Result<SurfaceFrame> surface_frame(const Patch& patch, double u, double v, int orientation = 1);


} // namespace dp

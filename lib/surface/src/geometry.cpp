// Normal, principal curvatures and directions from the fundamental forms.
//
// The second fundamental form is expressed in an orthonormal tangent basis
// (e1 along the longer partial, e2 = n x e1), where it is a symmetric 2x2
// matrix; its closed-form eigen-decomposition is stable at umbilics and
// flat points, where the textbook quadratic formula and I^-1 II eigenvectors
// are not (docs/dp-method.md, section 12); it needs no trigonometry.
#include <dp/geometry.hpp>

#include "frame_lanes.hpp"

#include <glm/geometric.hpp>

#include <cmath>
#include <string>

namespace dp {
namespace {

bool finite3(const glm::dvec3& v) { return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z); }

bool finite_derivs(const SurfaceDerivatives& d) {
  return finite3(d.p) && finite3(d.pu) && finite3(d.pv) && finite3(d.puu) && finite3(d.puv) && finite3(d.pvv);
}

using detail::k_singular_ratio;
using detail::k_umbilic_ratio;

// Curvatures and directions given a unit normal n (the frame's normal).
// frame_lanes.cpp restates this and frame_from_derivatives over lanes,
// operation for operation: change them together.
void principal_frame(const SurfaceDerivatives& d, const glm::dvec3& n, SurfaceFrame& f) {
  // Tangent basis: e1 along the longer partial projected into the tangent plane.
  const bool u_longer = glm::dot(d.pu, d.pu) >= glm::dot(d.pv, d.pv);
  const glm::dvec3 t_long = u_longer ? d.pu : d.pv;
  glm::dvec3 e1 = t_long - glm::dot(t_long, n) * n;
  e1 = glm::normalize(e1);
  const glm::dvec3 e2 = glm::cross(n, e1);
  // Jacobian columns in (e1, e2) coordinates: pu -> (a11, a21), pv -> (a12, a22).
  const double a11 = glm::dot(d.pu, e1), a21 = glm::dot(d.pu, e2);
  const double a12 = glm::dot(d.pv, e1), a22 = glm::dot(d.pv, e2);
  const double inv_det = 1.0 / (a11 * a22 - a12 * a21);
  // Second fundamental form in parameter coordinates.
  const double L = glm::dot(d.puu, n), M = glm::dot(d.puv, n), N = glm::dot(d.pvv, n);
  // S = A^-T B A^-1 with A^-1 = [[a22, -a12], [-a21, a11]] / det(A).
  const double i11 = a22 * inv_det, i12 = -a12 * inv_det, i21 = -a21 * inv_det, i22 = a11 * inv_det;
  // T = B A^-1
  const double t11 = L * i11 + M * i21, t12 = L * i12 + M * i22;
  const double t21 = M * i11 + N * i21, t22 = M * i12 + N * i22;
  const double s11 = i11 * t11 + i21 * t21;
  const double s12 = i11 * t12 + i21 * t22;
  const double s22 = i12 * t12 + i22 * t22;

  const double mean = 0.5 * (s11 + s22);
  const double half_diff = 0.5 * (s11 - s22);
  const double radius = std::sqrt(half_diff * half_diff + s12 * s12);
  const double scale = std::fmax(std::fmax(std::fabs(s11), std::fabs(s22)), std::fabs(s12));
  // Eigenvector (c, s) of k1 = mean + radius from whichever row of S - k1 I
  // is better conditioned: its larger component is at least `radius`.
  double c = 1.0, s = 0.0;
  if (radius > k_umbilic_ratio * scale) {
    const double x = half_diff >= 0.0 ? radius + half_diff : s12;
    const double y = half_diff >= 0.0 ? s12 : radius - half_diff;
    const double inv = 1.0 / std::sqrt(x * x + y * y);
    c = x * inv;
    s = y * inv;
  }
  const double k1 = mean + radius, k2 = mean - radius;
  const glm::dvec3 d1 = c * e1 + s * e2;  // direction of k1
  const glm::dvec3 d2 = -s * e1 + c * e2; // direction of k2; d1 x d2 = n
  if (std::fabs(k2) > std::fabs(k1)) {
    f.k_u = k2;
    f.k_v = k1;
    f.dir_u = d2;
    f.dir_v = -d1;
  } else {
    f.k_u = k1;
    f.k_v = k2;
    f.dir_u = d1;
    f.dir_v = d2;
  }
  f.normal = n;
}

bool frame_is_finite(const SurfaceFrame& f) {
  return finite3(f.position) && finite3(f.normal) && finite3(f.dir_u) && finite3(f.dir_v) &&
         std::isfinite(f.k_u) && std::isfinite(f.k_v);
}

} // namespace

bool frame_from_derivatives(const SurfaceDerivatives& d, int orientation, SurfaceFrame& frame) {
  if (!finite_derivs(d)) return false;
  const glm::dvec3 c = glm::cross(d.pu, d.pv);
  const double len = glm::length(c);
  if (!(len > k_singular_ratio * (glm::dot(d.pu, d.pu) + glm::dot(d.pv, d.pv)))) return false;
  SurfaceFrame f;
  f.position = d.p;
  principal_frame(d, c * (double(orientation) / len), f);
  if (!frame_is_finite(f)) return false;
  frame = f;
  return true;
}

Result<SurfaceFrame> surface_frame(const Patch& patch, double u, double v, int orientation) {
  const SurfaceDerivatives d = evaluate(patch, u, v);
  SurfaceFrame frame;
  if (frame_from_derivatives(d, orientation, frame)) return frame;
  if (!finite_derivs(d))
    return make_error(ErrorCode::non_finite, "surface derivatives are not finite at (u,v) = (" +
                                                 std::to_string(u) + ", " + std::to_string(v) + ")");

  // Singular point. Which way is the interior of the domain from here?
  const double su = (u - patch.u0 <= patch.u1 - u) ? 1.0 : -1.0;
  const double sv = (v - patch.v0 <= patch.v1 - v) ? 1.0 : -1.0;
  // Limit normal: if pv vanishes along u = const, pv ~ (u - u_edge) puv near the
  // edge, so pu x pv ~ (u - u_edge) pu x puv; symmetrically for pu.
  const double lu = glm::length(d.pu), lv = glm::length(d.pv);
  glm::dvec3 limit(0.0);
  if (lv <= lu) limit = su * glm::cross(d.pu, d.puv);
  else limit = sv * glm::cross(d.puv, d.pv);
  const double scale = glm::dot(d.pu, d.pu) + glm::dot(d.pv, d.pv) + glm::dot(d.puv, d.puv);
  const bool has_limit = glm::length(limit) > 1e-8 * scale;

  // Curvatures (and the normal, if no limit exists) from points a small
  // parameter step h inside. Their error is O(h) bias plus O(1e-16 / h^2)
  // cancellation (the fundamental forms vanish like h^2 at a collapsed edge),
  // so h is moderate and the O(h) term is removed by Richardson extrapolation
  // from h and 2h. The step grows until the inner points are regular.
  const double span_u = patch.u1 - patch.u0, span_v = patch.v1 - patch.v0;
  for (double step = 1e-4; step <= 0.1; step *= 4.0) {
    SurfaceFrame near, far;
    if (!frame_from_derivatives(evaluate(patch, u + su * step * span_u, v + sv * step * span_v), orientation, near) ||
        !frame_from_derivatives(evaluate(patch, u + 2 * su * step * span_u, v + 2 * sv * step * span_v),
                                orientation, far))
      continue;
    SurfaceFrame out = near;
    out.position = d.p;
    out.singular = true;
    // Extrapolate the signed-ordered curvatures, which vary smoothly even
    // where the magnitude order swaps.
    const double k1 = 2.0 * std::fmax(near.k_u, near.k_v) - std::fmax(far.k_u, far.k_v);
    const double k2 = 2.0 * std::fmin(near.k_u, near.k_v) - std::fmin(far.k_u, far.k_v);
    const bool near_u_is_k1 = near.k_u >= near.k_v;
    // Keep near's directions, attached to the curvature they belonged to.
    glm::dvec3 dir1 = near_u_is_k1 ? near.dir_u : near.dir_v;
    glm::dvec3 dir2 = near_u_is_k1 ? near.dir_v : near.dir_u;
    const glm::dvec3 n = has_limit ? glm::normalize(limit) * double(orientation) : near.normal;
    // Rotate into the plane of the limit normal and rebuild a right-handed frame.
    dir1 = dir1 - glm::dot(dir1, n) * n;
    if (glm::length(dir1) < 1e-6) dir1 = glm::cross(dir2, n);
    dir1 = glm::normalize(dir1);
    dir2 = glm::cross(n, dir1);
    out.normal = n;
    if (std::fabs(k2) > std::fabs(k1)) {
      out.k_u = k2, out.k_v = k1, out.dir_u = dir2, out.dir_v = -dir1;
    } else {
      out.k_u = k1, out.k_v = k2, out.dir_u = dir1, out.dir_v = dir2;
    }
    if (frame_is_finite(out)) return out;
  }
  return make_error(ErrorCode::degenerate, "no finite surface frame near (u,v) = (" + std::to_string(u) + ", " +
                                               std::to_string(v) + ")");
}


} // namespace dp

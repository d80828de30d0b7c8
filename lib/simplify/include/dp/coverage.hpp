// When a DP's rectangle covers a surface point, and how much of a surface a
// set of DPs leaves uncovered (holes). Simplification and the holes check use
// the same predicate, so "zero holes" means the same thing to both.
#pragma once

#include <dp/differential_point.hpp>
#include <dp/error.hpp>
#include <dp/patch.hpp>

#include <glm/vec3.hpp>

#include <cmath>
#include <cstdint>
#include <span>
#include <vector>

namespace dp {

// A point of the true surface with its unit normal.
struct SurfaceSample {
  glm::vec3 position;
  glm::vec3 normal;
};

struct CoverageTolerance {
  float epsilon = 0.1f;       // the store's epsilon (height_bound)
  float absolute = 0.0f;      // model units, added to the height bound (float rounding of positions)
  float min_normal_cos = 0.5f; // the point's normal within 60 degrees of the DP's: same side of the surface
  // Room left for a lossy codec to move the DP afterwards: the rectangle
  // shrinks by reserve_relative of its half-widths plus reserve_absolute, and
  // the height bound by reserve_absolute plus reserve_relative of the longer
  // half-width (a frame tilt of that many radians). Zero for a plain check.
  float reserve_relative = 0.0f;
  float reserve_absolute = 0.0f;
};

// The height bound of a DP over its rectangle: the larger of its osculating
// paraboloid's largest height, 0.5 (|k_u| lambda_u^2 + |k_v| lambda_v^2),
// times 1.25 for the gap between the circle of curvature and the paraboloid
// at |k| lambda <= 0.62, and epsilon times its longer half-width (epsilon as
// the largest height a rectangle may deviate by, relative to its size), which
// keeps nearly flat DPs from demanding an exactly flat surface.
inline float height_bound(const DifferentialPoint& q, float epsilon) {
  const float paraboloid =
      0.625f * (std::fabs(q.k_u) * q.lambda_u * q.lambda_u + std::fabs(q.k_v) * q.lambda_v * q.lambda_v);
  return std::fmax(paraboloid, epsilon * std::fmax(q.lambda_u, q.lambda_v));
}

// Radius of a ball around q.position that holds every point q can cover.
inline float coverage_radius(const DifferentialPoint& q, const CoverageTolerance& tol) {
  const float h = height_bound(q, tol.epsilon) + tol.absolute;
  return std::sqrt(q.lambda_u * q.lambda_u + q.lambda_v * q.lambda_v + h * h);
}

// What covers() needs of a DP, precomputed once for a DP tested against many
// points (simplification tests each against hundreds of witnesses): its frame,
// its shrunk half-widths and height bound. One cache line.
struct Coverer {
  glm::vec3 position, normal, dir_u, dir_v;
  float half_u, half_v;  // lambda_u and lambda_v times (1 - reserve_relative)
  float height;          // height_bound + tol.absolute
  float height_reserve;  // reserve_absolute + reserve_relative * the longer half-width
};
static_assert(sizeof(Coverer) == 64);

// An edge-clipped DP (clip_code) covers the clipped rectangle: its extents
// [-minus, plus] on each axis are an interval of half-width (plus + minus) / 2
// about (plus - minus) / 2, so the Coverer's centre moves by that much along
// the axis (in the tangent plane: the height test does not change) and
// covers() is the same symmetric test.
inline Coverer make_coverer(const DifferentialPoint& q, const CoverageTolerance& tol) {
  const float keep = 1.0f - tol.reserve_relative;
  if (is_clipped(q)) {
    const float pu = clip_extent(q, RectSide::plus_u), mu = clip_extent(q, RectSide::minus_u);
    const float pv = clip_extent(q, RectSide::plus_v), mv = clip_extent(q, RectSide::minus_v);
    return Coverer{q.position + (0.5f * (pu - mu)) * q.dir_u + (0.5f * (pv - mv)) * q.dir_v,
                   q.normal,
                   q.dir_u,
                   q.dir_v,
                   0.5f * (pu + mu) * keep,
                   0.5f * (pv + mv) * keep,
                   height_bound(q, tol.epsilon) + tol.absolute,
                   tol.reserve_absolute + tol.reserve_relative * std::fmax(q.lambda_u, q.lambda_v)};
  }
  return Coverer{q.position,
                 q.normal,
                 q.dir_u,
                 q.dir_v,
                 q.lambda_u * keep,
                 q.lambda_v * keep,
                 height_bound(q, tol.epsilon) + tol.absolute,
                 tol.reserve_absolute + tol.reserve_relative * std::fmax(q.lambda_u, q.lambda_v)};
}

// covers() below for a precomputed DP: the same operations in the same order,
// so the same answer bit for bit; tol must be the one c was made with.
inline bool covers(const Coverer& c, const SurfaceSample& y, const CoverageTolerance& tol, float margin = 0.0f) {
  const float cos_normals = y.normal.x * c.normal.x + y.normal.y * c.normal.y + y.normal.z * c.normal.z;
  if (cos_normals < tol.min_normal_cos) return false;
  const glm::vec3 d = y.position - c.position;
  const float a = d.x * c.dir_u.x + d.y * c.dir_u.y + d.z * c.dir_u.z;
  if (std::fabs(a) > c.half_u - margin - tol.reserve_absolute) return false;
  const float b = d.x * c.dir_v.x + d.y * c.dir_v.y + d.z * c.dir_v.z;
  if (std::fabs(b) > c.half_v - margin - tol.reserve_absolute) return false;
  const float h = d.x * c.normal.x + d.y * c.normal.y + d.z * c.normal.z;
  const float sin_normals = std::sqrt(std::fmax(0.0f, 1.0f - cos_normals * cos_normals));
  return std::fabs(h) <= c.height - margin * sin_normals - c.height_reserve;
}

// y is covered by q when its projection onto q's tangent plane falls inside
// q's rectangle, it lies within q's height bound of that plane, and its normal
// is on q's side.
//
// With margin m > 0 the test holds for the whole surface patch within
// distance m of y, not just for y: the rectangle is shrunk by m (projection
// onto the plane moves by at most the distance moved) and the height bound by
// m sin(angle between y's normal and q's), the height change along a surface
// with that tilt. Simplification tests its witnesses with their spacing as
// margin, so the surface between witnesses stays covered too.
inline bool covers(const DifferentialPoint& q, const SurfaceSample& y, const CoverageTolerance& tol,
                   float margin = 0.0f) {
  return covers(make_coverer(q, tol), y, tol, margin);
}

// The true surface of one patch at the cell centres of a grid x grid grid,
// u-major (sample (i,j) at index i * grid + j), oriented by `flip` the way
// the DPs were (sampling's outward flip). Fails only where no finite normal exists.
Status sample_surface(const Patch& patch, int grid, bool flip, std::vector<SurfaceSample>& out);

// The default tolerance for a model of the given bounding-box diagonal and a
// store of the given epsilon.
CoverageTolerance default_coverage_tolerance(double diagonal, double epsilon);

struct HolesReport {
  std::uint64_t samples = 0;
  std::uint64_t uncovered = 0;
  double fraction() const { return samples ? double(uncovered) / double(samples) : 0.0; }
};

// Samples every patch of the model on a grid x grid cell-centred grid and
// counts the samples no DP covers. `flip` as for sample_surface. The model is
// in the DPs' frame: relative_to(world model, the DPs' origin).
Result<HolesReport> count_holes(const Model& model, int grid, bool flip, std::span<const DifferentialPoint> dps,
                                const CoverageTolerance& tol);

} // namespace dp

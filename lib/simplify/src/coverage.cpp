#include <dp/coverage.hpp>
#include <dp/geometry.hpp>

#include "spatial_hash.hpp"

#include <dp/parallel.hpp>

#include <glm/common.hpp>
#include <glm/geometric.hpp>

#include <algorithm>
#include <cmath>
#include <string>

namespace dp {

// Through for_each_cell_centre: the derivatives (144 B a point) are only
// needed until the normal is taken, so the scratch stays a few MB at any grid
// instead of 144 B per sample (181 MB a patch at the witnesses of grid 280).
Status sample_surface(const Patch& patch, int grid, bool flip, std::vector<SurfaceSample>& out) {
  const std::size_t n = std::size_t(grid);
  out.resize(n * n);
  const int orientation = flip ? -1 : 1;
  return for_each_cell_centre(patch, n, [&](std::size_t i, std::size_t j, double u, double v,
                                            const SurfaceDerivatives& d) -> Status {
    glm::dvec3 normal = glm::cross(d.pu, d.pv) * double(orientation);
    const double len = glm::length(normal);
    if (len > 1e-10 * (glm::dot(d.pu, d.pu) + glm::dot(d.pv, d.pv)) && std::isfinite(len)) {
      normal /= len;
    } else {
      Result<SurfaceFrame> f = surface_frame(patch, u, v, orientation);
      if (!f) return f.error();
      normal = f.value().normal;
    }
    out[i * n + j] = SurfaceSample{glm::vec3(d.p), glm::vec3(normal)};
    return {};
  });
}

CoverageTolerance default_coverage_tolerance(double diagonal, double epsilon) {
  CoverageTolerance tol;
  tol.epsilon = float(epsilon);
  tol.absolute = float(1e-6 * diagonal);
  return tol;
}


Result<HolesReport> count_holes(const Model& model, int grid, bool flip, std::span<const DifferentialPoint> dps,
                                const CoverageTolerance& tol) {
  if (grid < 1 || grid > 20000)
    return make_error(ErrorCode::invalid_argument, "holes grid must be 1..20000, got " + std::to_string(grid));
  // Cell size >= the largest coverage radius: the 27 cells around a point
  // hold every DP that can cover it.
  float reach = 0.0f;
  for (const DifferentialPoint& q : dps) reach = std::max(reach, coverage_radius(q, tol));
  detail::SpatialHash index(reach);
  for (std::uint32_t i = 0; i < dps.size(); ++i) index.insert(dps[i].position, i);
  // Patches are counted on every core, each into its own slot; the counts
  // are integers, so the sum is the one-thread sum.
  const std::size_t patches = model.patches.size();
  std::vector<HolesReport> per_patch(patches);
  std::vector<Status> status(patches);
  parallel_for(patches, default_thread_count(), [&](std::size_t p) {
    std::vector<SurfaceSample> samples;
    if (Status s = sample_surface(model.patches[p], grid, flip, samples); !s) {
      status[p] = make_error(s.error().code, "patch " + std::to_string(p) + ": " + s.error().message);
      return;
    }
    for (const SurfaceSample& y : samples) {
      ++per_patch[p].samples;
      if (!index.any_near(y.position, [&](std::uint32_t i) { return covers(dps[i], y, tol); }))
        ++per_patch[p].uncovered;
    }
  });
  HolesReport report;
  for (std::size_t p = 0; p < patches; ++p) {
    if (!status[p]) return status[p].error();
    report.samples += per_patch[p].samples;
    report.uncovered += per_patch[p].uncovered;
  }
  return report;
}

} // namespace dp

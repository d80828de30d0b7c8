#include <dp/coverage.hpp>
#include <dp/geometry.hpp>

#include "spatial_hash.hpp"
#include "witness_grid.hpp"

#include <dp/parallel.hpp>

#include <glm/common.hpp>
#include <glm/geometric.hpp>

#include <algorithm>
#include <span>
#include <cmath>
#include <string>

namespace dp {

namespace detail {

// 16 rows of derivatives at a time (144 B a point; first derivatives only,
// all a normal needs): they are only needed until the normal is taken, so the scratch stays a few MB at any grid
// instead of 144 B per sample. The (u, v) of a cell centre is computed as
// the sampler computes it (u0 + (i + 0.5) du), so the points are sampling's own.
Status sample_surface_rect(const Patch& patch, std::size_t n, bool flip, std::size_t r0, std::size_t r1,
                           std::size_t c0, std::size_t c1, std::vector<SurfaceSample>& out) {
  constexpr std::size_t k_block_rows = 16;
  const std::size_t width = c1 - c0;
  out.resize((r1 - r0) * width);
  const double du = (patch.u1 - patch.u0) / double(n), dv = (patch.v1 - patch.v0) / double(n);
  std::vector<double> us(r1 - r0), vs(width);
  for (std::size_t i = r0; i < r1; ++i) us[i - r0] = patch.u0 + (double(i) + 0.5) * du;
  for (std::size_t j = c0; j < c1; ++j) vs[j - c0] = patch.v0 + (double(j) + 0.5) * dv;
  const int orientation = flip ? -1 : 1;
  std::vector<SurfaceDerivatives> derivs(std::min(r1 - r0, k_block_rows) * width);
  for (std::size_t b0 = 0; b0 < r1 - r0; b0 += k_block_rows) {
    const std::size_t rows = std::min(k_block_rows, r1 - r0 - b0);
    evaluate_grid_first(patch, std::span<const double>(us).subspan(b0, rows), vs,
                  std::span<SurfaceDerivatives>(derivs).first(rows * width));
    for (std::size_t i = 0; i < rows; ++i)
      for (std::size_t j = 0; j < width; ++j) {
        const SurfaceDerivatives& d = derivs[i * width + j];
        glm::dvec3 normal = glm::cross(d.pu, d.pv) * double(orientation);
        const double len = glm::length(normal);
        if (len > 1e-10 * (glm::dot(d.pu, d.pu) + glm::dot(d.pv, d.pv)) && std::isfinite(len)) {
          normal /= len;
        } else {
          Result<SurfaceFrame> f = surface_frame(patch, us[b0 + i], vs[j], orientation);
          if (!f) return f.error();
          normal = f.value().normal;
        }
        out[(b0 + i) * width + j] = SurfaceSample{glm::vec3(d.p), glm::vec3(normal)};
      }
  }
  return {};
}

} // namespace detail

Status sample_surface(const Patch& patch, int grid, bool flip, std::vector<SurfaceSample>& out) {
  const std::size_t n = std::size_t(grid);
  return detail::sample_surface_rect(patch, n, flip, 0, n, 0, n, out);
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
  index.build();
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

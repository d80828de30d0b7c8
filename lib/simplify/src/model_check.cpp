#include <dp/model_check.hpp>

#include <dp/geometry.hpp>
#include <dp/sampling.hpp>

#include <glm/geometric.hpp>

#include <algorithm>
#include <cmath>

namespace dp {
namespace {

// Derivatives from central differences of evaluate()'s positions only, so
// they share nothing with the closed-form derivatives but the position.
SurfaceDerivatives finite_differences(const Patch& patch, double u, double v, double hu, double hv) {
  auto p = [&](double du, double dv) { return evaluate(patch, u + du, v + dv).p; };
  SurfaceDerivatives d;
  d.p = p(0, 0);
  const glm::dvec3 pu_plus = p(hu, 0), pu_minus = p(-hu, 0), pv_plus = p(0, hv), pv_minus = p(0, -hv);
  d.pu = (pu_plus - pu_minus) / (2 * hu);
  d.pv = (pv_plus - pv_minus) / (2 * hv);
  d.puu = (pu_plus - 2.0 * d.p + pu_minus) / (hu * hu);
  d.pvv = (pv_plus - 2.0 * d.p + pv_minus) / (hv * hv);
  d.puv = (p(hu, hv) - p(hu, -hv) - p(-hu, hv) + p(-hu, -hv)) / (4 * hu * hv);
  return d;
}

double frame_error(const DifferentialPoint& q) {
  const glm::dvec3 n(q.normal), a(q.dir_u), b(q.dir_v);
  return std::max({std::fabs(glm::length(n) - 1), std::fabs(glm::length(a) - 1), std::fabs(glm::length(b) - 1),
                   std::fabs(glm::dot(n, a)), std::fabs(glm::dot(n, b)), std::fabs(glm::dot(a, b)),
                   glm::length(glm::cross(a, b) - n)});
}

} // namespace

Result<ModelCheck> check_model(const Model& model, std::span<const DifferentialPoint> dps, bool flipped,
                               double epsilon, int check_grid, int holes_grid) {
  if (check_grid < 1 || holes_grid < 1)
    return make_error(ErrorCode::out_of_range, "check grids must be at least 1");
  ModelCheck out;
  const double diag = control_bounds(model).diagonal();
  const double floor = diag > 0 ? 1.0 / diag : 1.0;
  for (const Patch& patch : model.patches) {
    const double hu = 1e-4 * (patch.u1 - patch.u0), hv = 1e-4 * (patch.v1 - patch.v0);
    for (int i = 0; i < check_grid; ++i)
      for (int j = 0; j < check_grid; ++j) {
        const double u = patch.u0 + (patch.u1 - patch.u0) * (i + 0.5) / check_grid;
        const double v = patch.v0 + (patch.v1 - patch.v0) * (j + 0.5) / check_grid;
        SurfaceFrame exact, fd;
        if (!frame_from_derivatives(evaluate(patch, u, v), 1, exact) ||
            !frame_from_derivatives(finite_differences(patch, u, v, hu, hv), 1, fd)) {
          ++out.curvature_skipped;
          continue;
        }
        ++out.curvature_points;
        // Compare signed-ordered pairs: magnitude order can swap between the two at |k1| ~ |k2|.
        const double e1 = std::fabs(std::max(exact.k_u, exact.k_v) - std::max(fd.k_u, fd.k_v));
        const double e2 = std::fabs(std::min(exact.k_u, exact.k_v) - std::min(fd.k_u, fd.k_v));
        const double scale = std::max(std::fabs(exact.k_u), floor);
        out.worst_curvature_error = std::max(out.worst_curvature_error, std::max(e1, e2) / scale);
      }
  }
  for (const DifferentialPoint& q : dps) {
    if (!is_finite(q)) {
      ++out.nonfinite_dps;
      continue;
    }
    out.worst_orthonormality = std::max(out.worst_orthonormality, frame_error(q));
  }
  Result<HolesReport> holes =
      count_holes(model, holes_grid, flipped, dps, default_coverage_tolerance(diag, epsilon));
  if (!holes) return holes.error();
  out.holes = holes.value();
  return out;
}

} // namespace dp

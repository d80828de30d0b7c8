// Pilot fits and the bias-noise balance of the radius.
#include "radius_choice.hpp"

#include "initial_normals.hpp"
#include "jet_fit.hpp"
#include "parallel_for.hpp"

#include <glm/geometric.hpp>

#include <algorithm>
#include <cmath>

namespace dp::mesh_detail {
namespace {

// Error model, relative to the largest curvature k, of a fit at s spacings h:
//   bias  = k_beta * (h k)^2 * s^2
//   noise = k_nu * (sigma / h) / ((h k) * s^3)
// with the constants measured on jittered torus meshes and clouds (the bias
// 0.10 to 0.26, the noise 7.6 to 12). The total is least at
//   s^10 = 1.5 k_nu^2 (sigma/h)^2 / (k_beta^2 (h k)^6).
constexpr double k_beta = 0.15;
constexpr double k_nu = 10.0;

double quantile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  const auto at = static_cast<std::ptrdiff_t>(q * static_cast<double>(v.size() - 1));
  std::nth_element(v.begin(), v.begin() + at, v.end());
  return v[static_cast<std::size_t>(at)];
}

// Fits a pilot round makes: 1000, or a twentieth of a smaller set (at least
// 250: the median residual and the 90th-percentile curvature of 250 fits
// move by a few percent, and the radius by a tenth of that, s ~ (noise /
// curvature^3)^(1/5)); three rounds of 1000 on kitten.xyz's 5,210 points
// were 41% of its estimator's instructions.
std::size_t pilot_points(std::size_t n) { return std::clamp<std::size_t>(n / 20, 250, 1000); }

// One pilot round at s spacings: noise and curvature, the fits on `threads` threads.
RadiusChoice pilot(const std::vector<glm::dvec3>& points, const PointIndex& index, double spacing, int degree, double s,
                   int threads) {
  const std::size_t stride = std::max<std::size_t>(1, points.size() / pilot_points(points.size()));
  const std::size_t count = (points.size() + stride - 1) / stride;
  std::vector<double> residual(count, -1.0), curvature(count, 0.0);
  const std::size_t needed = degree == 3 ? 20 : 12;
  parallel_for(count, threads, [&](std::size_t k) {
    const std::size_t i = k * stride;
    thread_local std::vector<Neighbour> nb;
    index.within(points[i], s * spacing, nb);
    if (nb.size() < needed) return;
    const glm::dvec3 n = pca_normal(points, nb, points[i], s * spacing);
    SurfaceFrame f;
    double res = 0;
    if (glm::length(n) == 0 || !jet_frame(points, nb, points[i], n, s * spacing, degree, f, &res)) return;
    residual[k] = res;
    curvature[k] = std::fabs(f.k_u);
  });
  std::vector<double> residuals, curvatures;
  for (std::size_t k = 0; k < count; ++k)
    if (residual[k] >= 0) residuals.push_back(residual[k]), curvatures.push_back(curvature[k]);
  return RadiusChoice{s, quantile(residuals, 0.5), quantile(curvatures, 0.9)};
}

double balanced_spacings(double noise, double curvature, double spacing) {
  const double a = spacing * curvature, sigma = noise / spacing;
  if (!(a > 0) || !(sigma > 0)) return k_min_radius_spacings;
  const double s10 = 1.5 * k_nu * k_nu * sigma * sigma / (k_beta * k_beta * std::pow(a, 6));
  const double s = std::pow(s10, 0.1);
  return std::isfinite(s) ? std::clamp(s, k_min_radius_spacings, k_max_radius_spacings) : k_min_radius_spacings;
}

} // namespace

RadiusChoice choose_radius(const std::vector<glm::dvec3>& points, const PointIndex& index, double spacing, int degree,
                           int threads) {
  RadiusChoice c{k_min_radius_spacings, 0, 0};
  if (!(spacing > 0)) return c;
  for (int round = 0; round < 3; ++round) {
    const RadiusChoice p = pilot(points, index, spacing, degree, c.spacings, threads);
    const double next = balanced_spacings(p.noise, p.curvature, spacing);
    c = RadiusChoice{next, p.noise, p.curvature};
    if (std::fabs(next - p.spacings) < 0.1 * p.spacings) break;
  }
  return c;
}

} // namespace dp::mesh_detail

// DPs at the points of a set, spatially ordered into chunks.
#include <dp/point_sampling.hpp>

#include <glm/common.hpp>

#include <algorithm>
#include <cmath>
#include <numeric>

namespace dp {
namespace {

glm::dvec3 point_origin(const Bounds& b) {
  const double d = b.diagonal();
  if (!(d > 0)) return b.min;
  const double unit = std::exp2(std::ceil(std::log2(d)));
  const glm::dvec3 c = 0.5 * (b.min + b.max);
  return {unit * std::round(c.x / unit), unit * std::round(c.y / unit), unit * std::round(c.z / unit)};
}

Bounds bounds_of(const std::vector<glm::dvec3>& p) {
  Bounds b{p.front(), p.front()};
  for (const glm::dvec3& q : p) {
    b.min = glm::min(b.min, q);
    b.max = glm::max(b.max, q);
  }
  return b;
}

// Point indices ordered by cell of a grid of about one chunk's points per cell.
std::vector<std::uint32_t> spatial_order(const std::vector<glm::dvec3>& p, const Bounds& b) {
  const double cells = std::max(1.0, std::cbrt(static_cast<double>(p.size()) / k_point_chunk_dps));
  const glm::dvec3 ext = glm::max(b.max - b.min, glm::dvec3(1e-300));
  auto cell = [&](const glm::dvec3& q) {
    const glm::dvec3 t = (q - b.min) / ext * cells;
    const auto c = [&](double v) { return static_cast<std::uint64_t>(std::clamp(v, 0.0, cells - 1e-9)); };
    const auto n = static_cast<std::uint64_t>(std::ceil(cells));
    return (c(t.z) * n + c(t.y)) * n + c(t.x);
  };
  std::vector<std::uint64_t> key(p.size());
  for (std::size_t i = 0; i < p.size(); ++i) key[i] = cell(p[i]);
  std::vector<std::uint32_t> order(p.size());
  std::iota(order.begin(), order.end(), 0u);
  std::stable_sort(order.begin(), order.end(), [&](std::uint32_t a, std::uint32_t c) { return key[a] < key[c]; });
  return order;
}

} // namespace

DifferentialPoint point_dp(const SurfaceFrame& f, const glm::dvec3& origin, double epsilon, double delta,
                           const PointSamplingParams& params) {
  DifferentialPoint d;
  d.position = glm::vec3(f.position - origin);
  d.normal = glm::vec3(f.normal);
  d.dir_u = glm::vec3(f.dir_u);
  d.dir_v = glm::vec3(f.dir_v);
  d.k_u = static_cast<float>(f.k_u);
  d.k_v = static_cast<float>(f.k_v);
  d.lambda_u = half_width(d.k_u, epsilon, delta);
  d.lambda_v = half_width(d.k_v, epsilon, delta);
  d.diffuse = params.diffuse;
  d.specular = params.specular;
  return d;
}

glm::dvec3 point_set_origin(const PointSet& set) { return point_origin(bounds_of(set.positions)); }

Result<SampledModel> sample_point_set(const PointSet& set, const CurvatureEstimate& est, const PointSamplingParams& params) {
  if (!(params.epsilon > 0 && params.epsilon <= 1)) return make_error(ErrorCode::invalid_argument, "sample_point_set: epsilon must be in (0, 1]");
  if (!std::isfinite(params.delta)) return make_error(ErrorCode::invalid_argument, "sample_point_set: delta must be finite");
  if (set.positions.empty() || est.frames.size() != set.positions.size())
    return make_error(ErrorCode::invalid_argument, "sample_point_set: the estimate does not match the point set");
  SampledModel s;
  s.epsilon = params.epsilon;
  s.delta = params.delta > 0 ? params.delta : k_point_delta_spacings * est.spacing;
  if (!(s.delta > 0)) s.delta = 1.0;
  const Bounds b = bounds_of(set.positions);
  s.origin = point_set_origin(set);
  const std::vector<std::uint32_t> order = spatial_order(set.positions, b);
  s.dps.reserve(order.size());
  for (std::size_t i = 0; i < order.size(); ++i) {
    if (i % k_point_chunk_dps == 0) s.patch_first.push_back(static_cast<std::uint32_t>(i));
    s.dps.push_back(point_dp(est.frames[order[i]], s.origin, s.epsilon, s.delta, params));
    if (!is_finite(s.dps.back()))
      return make_error(ErrorCode::non_finite, "sample_point_set: point " + std::to_string(order[i]) + " gives a non-finite DP");
  }
  s.patch_first.push_back(static_cast<std::uint32_t>(s.dps.size()));
  return s;
}

} // namespace dp

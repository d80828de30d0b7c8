// The estimator's driver: spacing and radius, initial normals, per-point fits on threads.
#include "initial_normals.hpp"
#include "jet_fit.hpp"
#include "parallel_for.hpp"
#include "point_index.hpp"
#include "radius_choice.hpp"

#include <dp/curvature_estimate.hpp>

#include <glm/geometric.hpp>

#include <algorithm>
#include <cmath>
#include <optional>
#include <thread>

namespace dp {
namespace {

using mesh_detail::Neighbour;

constexpr std::size_t k_spacing_rank = 8;

double spacing_with(const std::vector<glm::dvec3>& points, const mesh_detail::PointIndex& index) {
  const std::size_t stride = std::max<std::size_t>(1, points.size() / 20000);
  std::vector<double> d;
  std::vector<Neighbour> nb;
  for (std::size_t i = 0; i < points.size(); i += stride) {
    index.nearest(points[i], k_spacing_rank + 1, nb);
    if (nb.size() >= 2 && nb.back().distance2 > 0) d.push_back(std::sqrt(nb.back().distance2));
  }
  if (d.empty()) return 0.0;
  std::nth_element(d.begin(), d.begin() + static_cast<std::ptrdiff_t>(d.size() / 2), d.end());
  return d[d.size() / 2] * std::sqrt(3.14159265358979323846 / static_cast<double>(k_spacing_rank));
}

// The neighbourhood of p: within radius, or the nearest `needed` where the radius holds fewer.
double neighbourhood(const mesh_detail::PointIndex& index, const glm::dvec3& p, double radius, std::size_t needed,
                     std::vector<Neighbour>& nb) {
  index.within(p, radius, nb);
  if (nb.size() >= needed) return radius;
  index.nearest(p, needed, nb);
  return nb.empty() ? 0.0 : std::sqrt(nb.back().distance2) * 1.05;
}

SurfaceFrame flat_frame(const glm::dvec3& p, const glm::dvec3& n) {
  SurfaceFrame f;
  f.position = p;
  f.normal = glm::length(n) > 0 ? n : glm::dvec3(0, 0, 1);
  mesh_detail::tangent_basis(f.normal, f.dir_u, f.dir_v);
  return f;
}

struct Setup {
  const std::vector<glm::dvec3>& points;
  const mesh_detail::PointIndex& index;
  double radius;
  std::size_t needed;
  int threads;
};

// Unit normals to start from, one per point (zero where none can be had).
std::vector<glm::dvec3> initial_normals(const PointSet& set, const Setup& s, bool& propagated) {
  std::vector<glm::dvec3> n = set.is_mesh() ? mesh_detail::mesh_vertex_normals(set) : set.normals;
  propagated = n.empty();
  n.resize(set.positions.size(), glm::dvec3(0.0));
  mesh_detail::parallel_for(n.size(), s.threads, [&](std::size_t i) {
    const double len = glm::length(n[i]);
    if (len > 0 && std::isfinite(len)) { n[i] /= len; return; }
    thread_local std::vector<Neighbour> nb;
    const double support = neighbourhood(s.index, s.points[i], s.radius, s.needed, nb);
    n[i] = mesh_detail::pca_normal(s.points, nb, s.points[i], support);
  });
  if (propagated) mesh_detail::orient_by_propagation(s.points, s.index, n);
  return n;
}

bool fit_point(const Setup& s, const EstimatorParams& params, const glm::dvec3& start, std::size_t i, SurfaceFrame& out) {
  if (glm::length(start) == 0) return false;
  thread_local std::vector<Neighbour> nb;
  const double support = neighbourhood(s.index, s.points[i], s.radius, s.needed, nb);
  glm::dvec3 axis = start;
  bool ok = false;
  for (int pass = 0; pass < params.passes; ++pass) {
    SurfaceFrame f;
    if (!mesh_detail::jet_frame(s.points, nb, s.points[i], axis, support, params.degree, f)) break;
    out = f;
    axis = f.normal;
    ok = true;
  }
  return ok;
}

std::optional<Error> check_params(const PointSet& set, const EstimatorParams& p) {
  if (set.positions.empty()) return make_error(ErrorCode::invalid_argument, "estimate_curvature: no points");
  if (p.degree != 2 && p.degree != 3) return make_error(ErrorCode::invalid_argument, "estimate_curvature: degree must be 2 or 3");
  if (p.passes < 1) return make_error(ErrorCode::invalid_argument, "estimate_curvature: passes must be at least 1");
  if (p.threads < 0) return make_error(ErrorCode::invalid_argument, "estimate_curvature: threads must be >= 0");
  if (!std::isfinite(p.radius) || !std::isfinite(p.radius_spacings))
    return make_error(ErrorCode::invalid_argument, "estimate_curvature: radius and radius_spacings must be finite");
  return std::nullopt;
}

} // namespace

double estimate_spacing(const std::vector<glm::dvec3>& positions) {
  if (positions.size() < 2) return 0.0;
  const mesh_detail::PointIndex index(positions);
  return spacing_with(positions, index);
}

Result<CurvatureEstimate> estimate_curvature(const PointSet& set, const EstimatorParams& params) {
  if (auto err = check_params(set, params)) return *err;
  CurvatureEstimate est;
  const mesh_detail::PointIndex index(set.positions);
  est.spacing = spacing_with(set.positions, index);
  if (params.radius > 0) {
    est.radius = params.radius;
  } else if (params.radius_spacings > 0) {
    est.radius = params.radius_spacings * est.spacing;
  } else {
    const mesh_detail::RadiusChoice c = mesh_detail::choose_radius(set.positions, index, est.spacing, params.degree);
    est.radius = c.spacings * est.spacing;
    est.noise = c.noise;
  }
  est.degree = params.degree;
  est.passes = params.passes;
  est.threads = params.threads > 0 ? params.threads : std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
  const Setup s{set.positions, index, est.radius, static_cast<std::size_t>(params.degree == 3 ? 20 : 12), est.threads};
  const std::vector<glm::dvec3> start = initial_normals(set, s, est.propagated_normals);
  est.frames.resize(set.positions.size());
  std::atomic<std::size_t> fallbacks{0};
  mesh_detail::parallel_for(set.positions.size(), est.threads, [&](std::size_t i) {
    if (!fit_point(s, params, start[i], i, est.frames[i])) {
      est.frames[i] = flat_frame(set.positions[i], start[i]);
      fallbacks.fetch_add(1, std::memory_order_relaxed);
    }
  });
  est.fallbacks = fallbacks.load();
  return est;
}

} // namespace dp

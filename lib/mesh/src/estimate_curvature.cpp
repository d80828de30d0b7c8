// The estimator's driver: spacing and radius, initial normals, per-point fits on threads.
#include "initial_normals.hpp"
#include "jet_fit.hpp"
#include "parallel_for.hpp"
#include "point_index.hpp"
#include "radius_choice.hpp"

#include <dp/curvature_estimate.hpp>

#include <glm/geometric.hpp>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <memory>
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

// Fits read their neighbourhoods from fit_points (all points, or a subsample
// of them where the radius holds many more than a fit needs: see fit_subset).
struct Setup {
  const std::vector<glm::dvec3>& points;
  const std::vector<glm::dvec3>& fit_points;
  const mesh_detail::PointIndex& fit_index;
  double radius;
  std::size_t needed;
  int threads;
};

// The file's or the mesh's unit normals, one per point; zero where there are none.
std::vector<glm::dvec3> given_normals(const PointSet& set) {
  std::vector<glm::dvec3> n = set.is_mesh() ? mesh_detail::mesh_vertex_normals(set) : set.normals;
  n.resize(set.positions.size(), glm::dvec3(0.0));
  for (glm::dvec3& v : n) {
    const double len = glm::length(v);
    v = len > 0 && std::isfinite(len) ? v / len : glm::dvec3(0.0);
  }
  return n;
}

// The frame at point i from its neighbourhood: started from `start`, or where
// that is zero from the neighbourhood's PCA normal (sign arbitrary). False
// when no fit succeeds.
bool fit_point(const Setup& s, const EstimatorParams& params, const glm::dvec3& start, std::size_t i, SurfaceFrame& out) {
  thread_local std::vector<Neighbour> nb;
  const double support = neighbourhood(s.fit_index, s.points[i], s.radius, s.needed, nb);
  glm::dvec3 axis = glm::length(start) > 0 ? start : mesh_detail::pca_normal(s.fit_points, nb, s.points[i], support);
  if (glm::length(axis) == 0) return false;
  bool ok = false;
  for (int pass = 0; pass < params.passes; ++pass) {
    SurfaceFrame f;
    if (!mesh_detail::jet_frame(s.fit_points, nb, s.points[i], axis, support, params.degree, f)) break;
    out = f;
    axis = f.normal;
    ok = true;
  }
  return ok;
}

// The same surface seen from the other side: normal and curvatures negated,
// dir_v turned so that dir_u x dir_v = normal still.
void flip(SurfaceFrame& f) {
  f.normal = -f.normal;
  f.dir_v = -f.dir_v;
  f.k_u = -f.k_u;
  f.k_v = -f.k_v;
}

// A cloud without normals: its frames came from unoriented PCA starts; turn
// them to agree along the propagation tree (fallback frames without a normal
// stay out of it).
void orient_frames(const Setup& s, const mesh_detail::PointIndex& index, const std::vector<char>& has_normal,
                   const std::vector<std::uint32_t>& order, std::vector<SurfaceFrame>& frames) {
  std::vector<glm::dvec3> n(frames.size(), glm::dvec3(0.0));
  for (std::size_t i = 0; i < frames.size(); ++i)
    if (has_normal[i]) n[i] = frames[i].normal;
  mesh_detail::orient_by_propagation(s.points, index, n, s.threads, order);
  for (std::size_t i = 0; i < frames.size(); ++i)
    if (has_normal[i] && glm::dot(n[i], frames[i].normal) < 0) flip(frames[i]);
}

// Most neighbours a fit reads: where the radius holds more (noisy scans, whose
// chosen radius spans 12 spacings and more), fits read a deterministic
// subsample of this density. Noise averaging then stops at about this many
// points, which costs accuracy as 1 / sqrt(points) only where the radius is
// large: measured in CurvatureCloud.* and dp_bench_curvature.
constexpr double k_max_fit_neighbours = 160.0;

// Keeps a point when a hash of its index falls below the fraction, so the
// subsample does not alias with a scan's order.
std::vector<glm::dvec3> fit_subset(const std::vector<glm::dvec3>& points, double fraction) {
  std::vector<glm::dvec3> out;
  out.reserve(static_cast<std::size_t>(fraction * double(points.size())) + 16);
  const auto limit = static_cast<std::uint64_t>(fraction * 18446744073709551615.0);
  for (std::size_t i = 0; i < points.size(); ++i) {
    std::uint64_t z = i + 0x9e3779b97f4a7c15ull; // splitmix64
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
    z ^= z >> 31;
    if (z < limit) out.push_back(points[i]);
  }
  return out;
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
  est.degree = params.degree;
  est.passes = params.passes;
  est.threads = params.threads > 0 ? params.threads : std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
  if (params.radius > 0) {
    est.radius = params.radius;
  } else if (params.radius_spacings > 0) {
    est.radius = params.radius_spacings * est.spacing;
  } else {
    const mesh_detail::RadiusChoice c = mesh_detail::choose_radius(set.positions, index, est.spacing, params.degree, est.threads);
    est.radius = c.spacings * est.spacing;
    est.noise = c.noise;
  }
  const std::size_t needed = params.degree == 3 ? 20 : 12;
  // Points a radius holds: one per spacing^2 of surface (estimate_spacing).
  const double expected = est.spacing > 0 ? 3.14159265358979323846 * (est.radius / est.spacing) * (est.radius / est.spacing) : 0.0;
  const double fraction = expected > k_max_fit_neighbours ? k_max_fit_neighbours / expected : 1.0;
  std::vector<glm::dvec3> subset;
  std::unique_ptr<mesh_detail::PointIndex> subset_index;
  if (fraction < 1.0) {
    subset = fit_subset(set.positions, fraction);
    if (subset.size() < 4 * needed) subset.clear();
    else subset_index = std::make_unique<mesh_detail::PointIndex>(subset);
  }
  est.fit_points = subset_index ? subset.size() : set.positions.size();
  const Setup s{set.positions, subset_index ? subset : set.positions, subset_index ? *subset_index : index, est.radius,
                needed, est.threads};
  const std::vector<glm::dvec3> start = given_normals(set);
  est.propagated_normals = !set.is_mesh() && set.normals.empty();
  est.frames.resize(set.positions.size());
  std::vector<char> has_normal(set.positions.size(), 1);
  std::atomic<std::size_t> fallbacks{0};
  const std::vector<std::uint32_t> order = mesh_detail::locality_order(set.positions);
  mesh_detail::parallel_for(set.positions.size(), est.threads, [&](std::size_t k) {
    const std::size_t i = order[k];
    if (!fit_point(s, params, start[i], i, est.frames[i])) {
      est.frames[i] = flat_frame(set.positions[i], start[i]);
      has_normal[i] = glm::length(start[i]) > 0;
      fallbacks.fetch_add(1, std::memory_order_relaxed);
    }
  });
  if (est.propagated_normals) orient_frames(s, index, has_normal, order, est.frames);
  est.fallbacks = fallbacks.load();
  return est;
}

} // namespace dp

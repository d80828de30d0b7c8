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

// Points the spacing's median is taken over: a tenth of the set, 500 to 2,000.
// Its relative standard error is about 1.25 CV / sqrt(count), 1.5% at 500 for
// the spread of 8th-neighbour distances on meshes and scans (the radius is
// chosen to a tenth of that), while a k-nearest query at every point was half
// of a small scan's instructions (urban.las, kitten.xyz).
std::size_t spacing_samples(std::size_t n) { return std::clamp<std::size_t>(n / 10, 500, 2000); }

// On `threads` threads (the result does not depend on it): one slot per sampled point.
double spacing_with(const std::vector<glm::dvec3>& points, const mesh_detail::PointIndex& index, int threads) {
  const std::size_t stride = std::max<std::size_t>(1, points.size() / spacing_samples(points.size()));
  const std::size_t count = (points.size() + stride - 1) / stride;
  std::vector<double> slot(count, -1.0);
  mesh_detail::parallel_for(count, threads, [&](std::size_t k) {
    thread_local std::vector<Neighbour> nb;
    index.nearest(points[k * stride], k_spacing_rank + 1, nb);
    if (nb.size() >= 2 && nb.back().distance2 > 0) slot[k] = std::sqrt(nb.back().distance2);
  });
  std::vector<double> d;
  d.reserve(count);
  for (double v : slot)
    if (v >= 0) d.push_back(v);
  if (d.empty()) return 0.0;
  std::nth_element(d.begin(), d.begin() + static_cast<std::ptrdiff_t>(d.size() / 2), d.end());
  return d[d.size() / 2] * std::sqrt(3.14159265358979323846 / static_cast<double>(k_spacing_rank));
}

// The neighbourhood's support: the radius, or where nb (within the radius)
// holds fewer than `needed`, the nearest `needed` instead.
double fill_short(const mesh_detail::PointIndex& index, const glm::dvec3& p, double radius, std::size_t needed,
                  std::vector<Neighbour>& nb) {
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

// Consecutive points (Morton order: close together) share one tree query: a
// run of up to k_run points within radius / 2 of its first point p reads the
// points within radius + g of p (g the run's largest offset from p), and each
// point keeps those within radius of itself, the very set its own query
// returns (|q - p| <= |q - x| + |x - p|). A run reads up to 2.25 times the
// points one query does, and scanning them costs less than the queries it
// saves: on a noisy cloud (radius 12 spacings, runs of 16) the tree's
// searches were 30% of the instructions; meshes and clean clouds (radius 3
// spacings, runs of a few points) gain a few percent. (radius / 4: the same
// within 4%.)
class RunNeighbourhoods {
public:
  explicit RunNeighbourhoods(const Setup& s) : s_(s) {}

  // The neighbourhood of point k into nb (see fill_short); its support returned.
  // Calls go through a block [.., end) in increasing k.
  double of(std::size_t k, std::size_t end, std::vector<Neighbour>& nb) {
    const glm::dvec3& p = s_.points[k];
    if (k >= run_end_) start(k, end);
    if (run_end_ - run_start_ == 1) {
      s_.fit_index.within(p, s_.radius, nb);
    } else {
      // Every candidate written, the count advanced by those inside: no branch to mispredict.
      const double r2 = s_.radius * s_.radius;
      nb.resize(candidates_.size());
      std::size_t m = 0;
      for (std::size_t c = 0; c < candidates_.size(); ++c) {
        const glm::dvec3 d = position_[c] - p;
        const double d2 = glm::dot(d, d);
        nb[m] = {candidates_[c].index, d2};
        m += d2 < r2 ? 1 : 0;
      }
      nb.resize(m);
    }
    return fill_short(s_.fit_index, p, s_.radius, s_.needed, nb);
  }

private:
  static constexpr std::size_t k_run = 16;

  void start(std::size_t k, std::size_t end) {
    const glm::dvec3& p = s_.points[k];
    const double limit2 = s_.radius * s_.radius / 4;
    double g2 = 0;
    std::size_t j = k + 1;
    for (; j < end && j - k < k_run; ++j) {
      const glm::dvec3 d = s_.points[j] - p;
      const double d2 = glm::dot(d, d);
      if (!(d2 <= limit2)) break;
      g2 = std::max(g2, d2);
    }
    run_start_ = k, run_end_ = j;
    if (j == k + 1) return;
    // The margin keeps a point at distance just under the radius from a run's
    // member inside the wider query despite rounding.
    s_.fit_index.within(p, (s_.radius + std::sqrt(g2)) * (1 + 1e-9), candidates_);
    position_.resize(candidates_.size());
    for (std::size_t c = 0; c < candidates_.size(); ++c) position_[c] = s_.fit_points[candidates_[c].index];
  }

  const Setup& s_;
  std::size_t run_start_ = 0, run_end_ = 0;
  std::vector<Neighbour> candidates_;  // the run's wider query
  std::vector<glm::dvec3> position_;   // candidate c's point, laid out for the members' scans
};

// Cosine of the largest turn between a fit's axis and its normal for which
// another pass is skipped. Measured in CurvatureEstimate.* / CurvatureCloud.*:
// at 5 degrees every case's curvature, direction and normal error equals the
// 0.5-degree figure to the printed digit (noise 0.3 spacing: 7.510% against
// 7.518%), and a noisy cloud skips most refits (0.87x the process CPU time of
// dp_bench_curvature's noisy case).
constexpr double k_refit_cos = 0.9961946980917455; // cos(5 degrees)

// The frame at point i from its neighbourhood nb (of the fit points, with
// the support fill_short gave): started from `start`, or where that is zero
// from the neighbourhood's PCA normal (sign arbitrary). False when no fit succeeds.
bool fit_point(const Setup& s, const EstimatorParams& params, const glm::dvec3& start, std::size_t i, double support,
               const std::vector<Neighbour>& nb, SurfaceFrame& out) {
  glm::dvec3 axis = glm::length(start) > 0 ? start : mesh_detail::pca_normal(s.fit_points, nb, s.points[i], support);
  if (glm::length(axis) == 0) return false;
  bool ok = false;
  for (int pass = 0; pass < params.passes; ++pass) {
    SurfaceFrame f;
    if (!mesh_detail::jet_frame(s.fit_points, nb, s.points[i], axis, support, params.degree, f)) break;
    out = f;
    ok = true;
    // A refit in a frame turned by under k_refit_cos changes nothing the
    // estimate can resolve (the fit's own gradient already carries the tilt).
    if (glm::dot(axis, f.normal) > k_refit_cos) break;
    axis = f.normal;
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
// them to agree along the propagation tree over graph, the fits'
// neighbourhoods' rows (fallback frames without a normal stay out of it).
void orient_frames(const std::vector<glm::dvec3>& points, const std::vector<char>& has_normal,
                   const std::vector<std::uint32_t>& graph, std::vector<SurfaceFrame>& frames) {
  std::vector<glm::dvec3> n(frames.size(), glm::dvec3(0.0));
  for (std::size_t i = 0; i < frames.size(); ++i)
    if (has_normal[i]) n[i] = frames[i].normal;
  mesh_detail::orient_by_propagation(points, graph, n);
  for (std::size_t i = 0; i < frames.size(); ++i)
    if (has_normal[i] && glm::dot(n[i], frames[i].normal) < 0) flip(frames[i]);
}

// Most neighbours a fit reads: where the radius holds more (noisy scans, whose
// chosen radius spans 12 spacings and more), fits read a deterministic
// subsample of this density. Noise averaging then stops at about this many
// points, which costs accuracy as 1 / sqrt(points) only where the radius is
// large: measured in CurvatureCloud.* and dp_bench_curvature (160 gave 2.96% /
// 5.97% at noise 0.1 / 0.3 spacing, 100 gives 3.66% / 7.52%, inside the
// issue's 7% / 8% goals, for a quarter less CPU time a noisy point).
constexpr double k_max_fit_neighbours = 100.0;

// Keeps a point when a hash of its index in the input (original[k] for the
// k-th point) falls below the fraction, so the subsample does not alias with
// a scan's order, nor depend on the order the points are stored in.
// members receives the kept points' indices k, in order.
std::vector<glm::dvec3> fit_subset(const std::vector<glm::dvec3>& points, const std::vector<std::uint32_t>& original,
                                   double fraction, std::vector<std::uint32_t>& members) {
  std::vector<glm::dvec3> out;
  out.reserve(static_cast<std::size_t>(fraction * double(points.size())) + 16);
  members.clear();
  const auto limit = static_cast<std::uint64_t>(fraction * 18446744073709551615.0);
  for (std::size_t k = 0; k < points.size(); ++k) {
    std::uint64_t z = original[k] + 0x9e3779b97f4a7c15ull; // splitmix64
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
    z ^= z >> 31;
    if (z < limit) out.push_back(points[k]), members.push_back(std::uint32_t(k));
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
  return spacing_with(positions, index, static_cast<int>(default_thread_count()));
}

namespace {

// The radius from the parameters, or chosen from the data (est's spacing set).
void set_radius(const std::vector<glm::dvec3>& points, const mesh_detail::PointIndex& index, const EstimatorParams& params,
                CurvatureEstimate& est) {
  if (params.radius > 0) {
    est.radius = params.radius;
  } else if (params.radius_spacings > 0) {
    est.radius = params.radius_spacings * est.spacing;
  } else {
    const mesh_detail::RadiusChoice c = mesh_detail::choose_radius(points, index, est.spacing, params.degree, est.threads);
    est.radius = c.spacings * est.spacing;
    est.noise = c.noise;
  }
}

// The points fits read (a subsample where the radius holds many more than a
// fit needs, see k_max_fit_neighbours) and their index; empty when all are read.
struct FitPoints {
  std::vector<glm::dvec3> points;
  std::vector<std::uint32_t> members;  // points[m] is the input's point members[m]
  std::vector<std::uint32_t> slot;     // per input point: its m, or UINT32_MAX
  std::unique_ptr<mesh_detail::PointIndex> index;
};

FitPoints fit_points_of(const std::vector<glm::dvec3>& points, const std::vector<std::uint32_t>& original,
                        const CurvatureEstimate& est, std::size_t needed) {
  // Points a radius holds: one per spacing^2 of surface (estimate_spacing).
  const double expected = est.spacing > 0 ? 3.14159265358979323846 * (est.radius / est.spacing) * (est.radius / est.spacing) : 0.0;
  FitPoints f;
  if (!(expected > k_max_fit_neighbours)) return f;
  f.points = fit_subset(points, original, k_max_fit_neighbours / expected, f.members);
  if (f.points.size() < 4 * needed) {
    f.points.clear(), f.members.clear();
    return f;
  }
  f.index = std::make_unique<mesh_detail::PointIndex>(f.points);
  f.slot.assign(points.size(), UINT32_MAX);
  for (std::size_t m = 0; m < f.members.size(); ++m) f.slot[f.members[m]] = std::uint32_t(m);
  return f;
}

// The subsample point nearest p (from a fit's neighbourhood over the subsample).
std::uint32_t nearest_of(const std::vector<Neighbour>& nb) {
  std::uint32_t best = UINT32_MAX;
  double d2 = 0;
  for (const Neighbour& q : nb)
    if (best == UINT32_MAX || q.distance2 < d2 || (q.distance2 == d2 && q.index < best)) best = q.index, d2 = q.distance2;
  return best;
}

// A cloud without normals whose fits read a subsample (fit.index): the
// subsample's frames agree along the propagation tree over graph (its rows,
// over the subsample), and every other point's frame agrees with its nearest
// subsample point's, anchor[k], which lies within a fit's radius. The full
// graph's k-NN over every point took 14% of a noisy cloud's time, and this
// runs where the radius spans 12 spacings and more (the subsample holds about
// 100 points a radius): a sheet closer than that to another is smoothed
// across by the fits already. An anchor without a normal (a fallback frame)
// is replaced by the nearest subsample point that has one.
void orient_through_subset(const FitPoints& fit, const std::vector<std::uint32_t>& graph,
                           const std::vector<std::uint32_t>& anchor, const std::vector<char>& has_normal,
                           std::vector<SurfaceFrame>& frames) {
  const std::vector<std::uint32_t>& members = fit.members;
  std::vector<SurfaceFrame> sub(members.size());
  std::vector<char> sub_has(members.size());
  for (std::size_t m = 0; m < members.size(); ++m) sub[m] = frames[members[m]], sub_has[m] = has_normal[members[m]];
  orient_frames(fit.points, sub_has, graph, sub);
  for (std::size_t m = 0; m < members.size(); ++m) frames[members[m]] = sub[m];
  std::vector<Neighbour> nb;
  for (std::size_t k = 0; k < frames.size(); ++k) {
    if (!has_normal[k] || fit.slot[k] != UINT32_MAX) continue;
    std::uint32_t a = anchor[k];
    if (a == UINT32_MAX || !sub_has[a]) {
      fit.index->nearest(frames[k].position, 32, nb);
      a = UINT32_MAX;
      for (const Neighbour& q : nb)
        if (sub_has[q.index]) {
          a = q.index;
          break;
        }
    }
    if (a != UINT32_MAX && glm::dot(sub[a].normal, frames[k].normal) < 0) flip(frames[k]);
  }
}

} // namespace

// The work runs on a copy of the points in Morton order (locality_order):
// a query's neighbours then lie close together in memory, in the k-d tree's
// leaves and in the fits' reads, which were bound by cache misses in input order.
Result<CurvatureEstimate> estimate_curvature(const PointSet& set, const EstimatorParams& params) {
  if (auto err = check_params(set, params)) return *err;
  const std::size_t n = set.positions.size();
  const std::vector<std::uint32_t> order = mesh_detail::locality_order(set.positions);
  std::vector<glm::dvec3> points(n);
  for (std::size_t k = 0; k < n; ++k) points[k] = set.positions[order[k]];
  CurvatureEstimate est;
  const mesh_detail::PointIndex index(points);
  est.degree = params.degree;
  est.passes = params.passes;
  est.threads = params.threads > 0 ? params.threads : static_cast<int>(default_thread_count());
  est.spacing = spacing_with(points, index, est.threads);
  set_radius(points, index, params, est);
  const std::size_t needed = params.degree == 3 ? 20 : 12;
  const FitPoints fit = fit_points_of(points, order, est, needed);
  est.fit_points = fit.index ? fit.points.size() : n;
  const Setup s{points, fit.index ? fit.points : points, fit.index ? *fit.index : index, est.radius, needed, est.threads};
  const std::vector<glm::dvec3> given = given_normals(set);
  est.propagated_normals = !set.is_mesh() && set.normals.empty();
  std::vector<SurfaceFrame> frames(n);
  std::vector<char> has_normal(n, 1);
  std::atomic<std::size_t> fallbacks{0};
  // The fits' neighbourhoods give the orientation graph's rows: over every
  // point, or over the subsample they read (see orient_through_subset).
  constexpr std::size_t row = mesh_detail::k_orientation_neighbours;
  const bool orient = est.propagated_normals;
  std::vector<std::uint32_t> graph(orient ? (fit.index ? fit.points.size() : n) * row : 0);
  std::vector<std::uint32_t> anchor(orient && fit.index ? n : 0, UINT32_MAX);
  mesh_detail::parallel_blocks(n, est.threads, [&](std::size_t begin, std::size_t end) {
    RunNeighbourhoods runs(s);
    std::vector<Neighbour> nb;
    bool previous_ok = false;
    for (std::size_t k = begin; k < end; ++k) {
      const double support = runs.of(k, end, nb);
      const glm::dvec3& start = given[order[k]];
      // Without a normal of its own, a point's first fit is made in the frame
      // of the fit before it (Morton order) where that point lies within
      // radius / 2, so turned by about half the radius times the curvature
      // and refit past 5 degrees, instead of its neighbourhood's PCA (14% of
      // a noisy cloud's instructions). The sign is arbitrary either way (orient_frames).
      const bool hint = glm::length(start) == 0 && previous_ok &&
                        glm::dot(points[k] - points[k - 1], points[k] - points[k - 1]) <= 0.25 * est.radius * est.radius;
      const bool ok = fit_point(s, params, hint ? frames[k - 1].normal : start, k, support, nb, frames[k]);
      previous_ok = ok;
      if (orient && !fit.index) mesh_detail::nearest_row(nb, std::uint32_t(k), &graph[k * row]);
      else if (orient && fit.slot[k] != UINT32_MAX) mesh_detail::nearest_row(nb, fit.slot[k], &graph[fit.slot[k] * row]);
      else if (orient) anchor[k] = nearest_of(nb);
      if (!ok) {
        frames[k] = flat_frame(points[k], start);
        has_normal[k] = glm::length(start) > 0;
        fallbacks.fetch_add(1, std::memory_order_relaxed);
      }
    }
  });
  if (orient && fit.index) orient_through_subset(fit, graph, anchor, has_normal, frames);
  else if (orient) orient_frames(points, has_normal, graph, frames);
  est.fallbacks = fallbacks.load();
  est.frames.resize(n);
  for (std::size_t k = 0; k < n; ++k) est.frames[order[k]] = frames[k];
  return est;
}

} // namespace dp

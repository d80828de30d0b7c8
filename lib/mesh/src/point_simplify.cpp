// Witnesses of a mesh or cloud, and its DPs simplified against them.
#include "initial_normals.hpp"

#include <dp/point_simplify.hpp>

#include <glm/geometric.hpp>

#include <algorithm>
#include <cmath>

namespace dp {
namespace {

// Half the circumradius of a triangle's quarter (midpoint subdivision halves
// every length), capped at half its longest edge for slivers.
double quarter_radius(const glm::dvec3& a, const glm::dvec3& b, const glm::dvec3& c) {
  const double la = glm::length(b - c), lb = glm::length(c - a), lc = glm::length(a - b);
  const double area2 = glm::length(glm::cross(b - a, c - a)); // twice the area
  const double longest = std::max({la, lb, lc});
  const double circumradius = area2 > 0 ? la * lb * lc / (2.0 * area2) : longest;
  return 0.5 * std::min(circumradius, longest);
}

SurfaceSample sample_at(const glm::dvec3& p, const glm::dvec3& n, const glm::dvec3& origin) {
  return SurfaceSample{glm::vec3(p - origin), glm::vec3(n)};
}

std::vector<CoverWitness> mesh_witnesses(const PointSet& set, const CurvatureEstimate& est, const glm::dvec3& origin,
                                         std::vector<std::uint32_t>& sources) {
  std::vector<glm::dvec3> normals = mesh_detail::mesh_vertex_normals(set);
  for (std::size_t i = 0; i < normals.size(); ++i)
    if (glm::length(normals[i]) == 0) normals[i] = est.frames[i].normal;
  std::vector<double> margin(set.positions.size(), 0.0);
  std::vector<std::pair<std::uint64_t, double>> edges; // (min << 32 | max, margin)
  edges.reserve(set.triangles.size() * 3);
  for (const auto& t : set.triangles) {
    const double m = quarter_radius(set.positions[t[0]], set.positions[t[1]], set.positions[t[2]]);
    for (int k = 0; k < 3; ++k) {
      const std::uint32_t a = t[k], b = t[(k + 1) % 3];
      margin[a] = std::max(margin[a], m);
      if (a != b) edges.emplace_back(std::uint64_t(std::min(a, b)) << 32 | std::max(a, b), m);
    }
  }
  std::sort(edges.begin(), edges.end());
  std::vector<CoverWitness> out;
  out.reserve(set.positions.size() + edges.size() / 2);
  for (std::size_t i = 0; i < set.positions.size(); ++i) {
    out.push_back({sample_at(set.positions[i], normals[i], origin), float(margin[i])});
    sources.push_back(std::uint32_t(i));
  }
  for (std::size_t e = 0; e < edges.size();) {
    const std::uint64_t key = edges[e].first;
    double m = 0;
    for (; e < edges.size() && edges[e].first == key; ++e) m = std::max(m, edges[e].second);
    const std::uint32_t a = std::uint32_t(key >> 32), b = std::uint32_t(key & 0xffffffffu);
    glm::dvec3 n = normals[a] + normals[b];
    n = glm::length(n) > 0 ? glm::normalize(n) : normals[a];
    out.push_back({sample_at(0.5 * (set.positions[a] + set.positions[b]), n, origin), float(m)});
    sources.push_back(a);
  }
  return out;
}

} // namespace

double point_set_diagonal(const PointSet& set) {
  if (set.positions.empty()) return 0.0;
  glm::dvec3 lo = set.positions.front(), hi = lo;
  for (const glm::dvec3& p : set.positions) lo = glm::min(lo, p), hi = glm::max(hi, p);
  return glm::length(hi - lo);
}

std::vector<CoverWitness> point_set_witnesses(const PointSet& set, const CurvatureEstimate& est, const glm::dvec3& origin,
                                              std::vector<std::uint32_t>* sources) {
  std::vector<std::uint32_t> own;
  std::vector<std::uint32_t>& src = sources ? *sources : own;
  src.clear();
  if (set.is_mesh()) return mesh_witnesses(set, est, origin, src);
  std::vector<CoverWitness> out;
  out.reserve(set.positions.size());
  for (std::size_t i = 0; i < set.positions.size(); ++i) {
    out.push_back({sample_at(set.positions[i], est.frames[i].normal, origin), float(0.5 * est.spacing)});
    src.push_back(std::uint32_t(i));
  }
  return out;
}

namespace {

// The DPs of sampled, and one more at each witness none of them covers.
std::vector<DifferentialPoint> with_gap_dps(const CurvatureEstimate& est, const SampledModel& sampled,
                                            const std::vector<CoverWitness>& witnesses,
                                            const std::vector<std::uint32_t>& sources, double diagonal) {
  const std::vector<std::uint8_t> covered =
      covered_samples(witness_samples(witnesses), sampled.dps, default_coverage_tolerance(diagonal, sampled.epsilon));
  std::vector<DifferentialPoint> dps = sampled.dps;
  PointSamplingParams colours;
  colours.diffuse = sampled.dps.front().diffuse;
  colours.specular = sampled.dps.front().specular;
  for (std::size_t w = 0; w < witnesses.size(); ++w) {
    if (covered[w]) continue;
    SurfaceFrame f = est.frames[sources[w]];
    f.position = sampled.origin + glm::dvec3(witnesses[w].sample.position);
    dps.push_back(point_dp(f, sampled.origin, sampled.epsilon, sampled.delta, colours));
  }
  return dps;
}

} // namespace

Result<SampledModel> simplify_point_samples(const PointSet& set, const CurvatureEstimate& est, const SampledModel& sampled,
                                            const CoverParams& params, PointSimplifyStats* stats, const ProgressFn& progress) {
  if (est.frames.size() != set.positions.size() || sampled.dps.size() != set.positions.size())
    return make_error(ErrorCode::invalid_argument, "simplify_point_samples: the estimate or the samples do not match the point set");
  std::vector<std::uint32_t> sources;
  const std::vector<CoverWitness> witnesses = point_set_witnesses(set, est, sampled.origin, &sources);
  const double diagonal = std::max(point_set_diagonal(set), 1e-30);
  const std::vector<DifferentialPoint> dps = with_gap_dps(est, sampled, witnesses, sources, diagonal);
  Result<CoverResult> cover = simplify_by_cover(dps, sampled.epsilon, witnesses, diagonal, params, progress);
  if (!cover) return cover.error();
  SampledModel out = sampled;
  out.dps.clear();
  out.patch_first.clear();
  for (std::uint32_t i : cover.value().kept) {
    if (out.dps.size() % k_point_chunk_dps == 0) out.patch_first.push_back(std::uint32_t(out.dps.size()));
    out.dps.push_back(dps[i]);
  }
  out.patch_first.push_back(std::uint32_t(out.dps.size()));
  if (stats) {
    stats->added_dps = dps.size() - sampled.dps.size();
    stats->cover = std::move(cover.value());
  }
  return out;
}

} // namespace dp

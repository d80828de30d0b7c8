#include <dp/compare.hpp>

#include <glm/common.hpp>
#include <glm/geometric.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <unordered_map>
#include <vector>

namespace dp {
namespace {

glm::dvec3 to_d(const glm::vec3& v) { return glm::dvec3(v); }

} // namespace

double frame_angle_radians(const DifferentialPoint& a, const DifferentialPoint& b) {
  const glm::dvec3 au = to_d(a.dir_u), av = to_d(a.dir_v), an = to_d(a.normal);
  const glm::dvec3 bu = to_d(b.dir_u), bv = to_d(b.dir_v), bn = to_d(b.normal);
  // R = B A^T: cos from its trace, sin from its axial vector (well conditioned near 0).
  const double c = 0.5 * (glm::dot(au, bu) + glm::dot(av, bv) + glm::dot(an, bn) - 1.0);
  const glm::dvec3 axial = glm::cross(au, bu) + glm::cross(av, bv) + glm::cross(an, bn);
  const double s = 0.5 * glm::length(axial);
  return std::atan2(s, std::clamp(c, -1.0, 1.0));
}

void compare_dps(std::span<const DifferentialPoint> reference, std::span<const DifferentialPoint> other,
                 double curvature_floor, CompareStats& stats) {
  stats.reference_dps += reference.size();
  stats.other_dps += other.size();
  if (reference.empty()) return;
  glm::vec3 lo = reference[0].position, hi = lo;
  for (const DifferentialPoint& dp : reference) lo = glm::min(lo, dp.position), hi = glm::max(hi, dp.position);
  const glm::vec3 extent = hi - lo;
  const double largest = std::max({double(extent.x), double(extent.y), double(extent.z), 1e-30});
  const double cell = largest / std::max(1.0, std::sqrt(double(reference.size())));
  const auto key_of = [&](const glm::dvec3& p, int dx, int dy, int dz) {
    const auto c = [&](int k, int d) { return std::int64_t(std::floor((p[k] - double(lo[k])) / cell)) + d; };
    return (c(0, dx) * 73856093) ^ (c(1, dy) * 19349663) ^ (c(2, dz) * 83492791);
  };
  std::unordered_map<std::int64_t, std::vector<std::uint32_t>> grid;
  for (std::uint32_t i = 0; i < reference.size(); ++i) grid[key_of(to_d(reference[i].position), 0, 0, 0)].push_back(i);

  std::vector<char> hit(reference.size(), 0);
  for (const DifferentialPoint& dp : other) {
    const glm::dvec3 p = to_d(dp.position);
    double best = std::numeric_limits<double>::infinity();
    std::int64_t best_i = -1;
    for (int d = 0; d < 27; ++d) {
      auto it = grid.find(key_of(p, d % 3 - 1, d / 3 % 3 - 1, d / 9 - 1));
      if (it == grid.end()) continue;
      for (std::uint32_t i : it->second) {
        const double dist = glm::length(to_d(reference[i].position) - p);
        if (dist < best) best = dist, best_i = i;
      }
    }
    if (best_i < 0 || best > cell) { // far from every neighbour cell: search everything
      for (std::uint32_t i = 0; i < reference.size(); ++i) {
        const double dist = glm::length(to_d(reference[i].position) - p);
        if (dist < best) best = dist, best_i = i;
      }
    }
    const DifferentialPoint& ref = reference[std::size_t(best_i)];
    hit[std::size_t(best_i)] = 1;
    stats.max_position_error = std::max(stats.max_position_error, best);
    stats.sum_position_error += best;
    stats.max_frame_degrees = std::max(stats.max_frame_degrees, frame_angle_radians(ref, dp) * 180.0 / M_PI);
    for (int k = 0; k < 2; ++k) {
      const double kr = k == 0 ? ref.k_u : ref.k_v, ko = k == 0 ? dp.k_u : dp.k_v;
      const double rel = std::fabs(ko - kr) / std::max(std::fabs(kr), curvature_floor);
      stats.max_curvature_relative = std::max(stats.max_curvature_relative, rel);
    }
    if (!(ref.diffuse == dp.diffuse) || !(ref.specular == dp.specular)) ++stats.colour_mismatches;
  }
  for (char h : hit) stats.unmatched += h ? 0 : 1;
}

} // namespace dp

#include "point_order.hpp"

#include <glm/common.hpp>
#include <glm/geometric.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

namespace dp::detail {
namespace {

std::uint64_t spread_bits(std::uint64_t x) { // 21 bits -> every third bit
  x &= 0x1FFFFF;
  x = (x | x << 32) & 0x1F00000000FFFFull;
  x = (x | x << 16) & 0x1F0000FF0000FFull;
  x = (x | x << 8) & 0x100F00F00F00F00Full;
  x = (x | x << 4) & 0x10C30C30C30C30C3ull;
  x = (x | x << 2) & 0x1249249249249249ull;
  return x;
}

struct Box {
  glm::vec3 lo{0.0f}, hi{0.0f};
};

Box bounds_of(std::span<const DifferentialPoint> dps) {
  Box b;
  if (dps.empty()) return b;
  b.lo = b.hi = dps[0].position;
  for (const DifferentialPoint& dp : dps) b.lo = glm::min(b.lo, dp.position), b.hi = glm::max(b.hi, dp.position);
  return b;
}

std::vector<std::uint32_t> morton_order(std::span<const DifferentialPoint> dps) {
  const Box b = bounds_of(dps);
  const glm::vec3 extent = b.hi - b.lo;
  const float scale = std::max({extent.x, extent.y, extent.z});
  std::vector<std::pair<std::uint64_t, std::uint32_t>> keys(dps.size());
  for (std::size_t i = 0; i < dps.size(); ++i) {
    std::uint64_t key = 0;
    for (int k = 0; k < 3; ++k) {
      const double t = scale > 0 ? double(dps[i].position[k] - b.lo[k]) / double(scale) : 0.0;
      key |= spread_bits(std::uint64_t(std::clamp(t, 0.0, 1.0) * 2097151.0)) << k;
    }
    keys[i] = {key, std::uint32_t(i)};
  }
  std::sort(keys.begin(), keys.end());
  std::vector<std::uint32_t> order(dps.size());
  for (std::size_t i = 0; i < keys.size(); ++i) order[i] = keys[i].second;
  return order;
}

// Nearest-neighbour chain over a uniform grid of about one DP per cell of
// the surface (cell = largest extent / sqrt(n)), searched in growing shells.
std::vector<std::uint32_t> chain_order(std::span<const DifferentialPoint> dps) {
  const std::size_t n = dps.size();
  const Box b = bounds_of(dps);
  const glm::vec3 extent = b.hi - b.lo;
  const double largest = std::max({double(extent.x), double(extent.y), double(extent.z), 1e-30});
  double cell = largest / std::max(1.0, std::sqrt(double(n)));
  int dim[3];
  for (;;) { // at most about 8 cells per DP, whatever the chunk's shape
    for (int k = 0; k < 3; ++k) dim[k] = int(std::min(double(extent[k]) / cell, 4096.0)) + 1;
    if (double(dim[0]) * dim[1] * dim[2] <= 8.0 * double(n) + 64.0) break;
    cell *= 1.25;
  }
  const auto cell_of = [&](const glm::vec3& p, int k) {
    return std::clamp(int(double(p[k] - b.lo[k]) / cell), 0, dim[k] - 1);
  };
  const std::size_t cells = std::size_t(dim[0]) * dim[1] * dim[2];
  // Cells as ranges of a CSR array; visited DPs are swapped out of the live prefix of their cell.
  std::vector<std::uint32_t> start(cells + 1, 0), live(cells, 0), slot(n), members(n);
  std::vector<std::uint32_t> cell_index(n);
  for (std::size_t i = 0; i < n; ++i) {
    const glm::vec3& p = dps[i].position;
    cell_index[i] = std::uint32_t((std::size_t(cell_of(p, 2)) * dim[1] + cell_of(p, 1)) * dim[0] + cell_of(p, 0));
    ++start[cell_index[i] + 1];
  }
  for (std::size_t c = 0; c < cells; ++c) start[c + 1] += start[c];
  for (std::size_t i = 0; i < n; ++i) {
    const std::uint32_t c = cell_index[i];
    slot[i] = start[c] + live[c]++;
    members[slot[i]] = std::uint32_t(i);
  }
  const auto remove = [&](std::uint32_t i) {
    const std::uint32_t c = cell_index[i];
    const std::uint32_t last = start[c] + --live[c];
    const std::uint32_t other = members[last];
    std::swap(members[slot[i]], members[last]);
    slot[other] = slot[i];
    slot[i] = last;
  };

  std::vector<std::uint32_t> fallback; // Morton order, computed at the first jump
  std::vector<char> visited(n, 0);
  std::size_t fallback_pos = 0;
  std::vector<std::uint32_t> order;
  order.reserve(n);
  constexpr int k_max_shell = 3;
  std::uint32_t current = 0;
  for (std::size_t step = 0; step < n; ++step) {
    order.push_back(current);
    visited[current] = 1;
    remove(current);
    if (step + 1 == n) break;
    const glm::vec3 p = dps[current].position;
    const int cx = cell_of(p, 0), cy = cell_of(p, 1), cz = cell_of(p, 2);
    // The squared distance from p to the nearest face, with cells beyond it,
    // of the box of cells within Chebyshev distance `shell` of (cx, cy, cz).
    const auto searched_clearance = [&](const glm::vec3& q, int x, int y, int z, int shell) {
      const int c[3] = {x, y, z};
      double clearance = std::numeric_limits<double>::infinity();
      for (int k = 0; k < 3; ++k) {
        const double offset = double(q[k] - b.lo[k]);
        if (c[k] - shell > 0) clearance = std::min(clearance, offset - double(c[k] - shell) * cell);
        if (c[k] + shell < dim[k] - 1) clearance = std::min(clearance, double(c[k] + shell + 1) * cell - offset);
      }
      // Less a margin for the float rounding of offsets and distances.
      clearance -= 1e-6 * largest;
      return clearance <= 0.0 ? 0.0 : clearance * clearance * (1.0 - 1e-5);
    };
    double best = std::numeric_limits<double>::infinity();
    std::int64_t best_i = -1;
    const auto scan = [&](int x, int y, int z) {
      const std::size_t c = (std::size_t(z) * dim[1] + y) * dim[0] + x;
      for (std::uint32_t s = start[c]; s < start[c] + live[c]; ++s) {
        const std::uint32_t j = members[s];
        const glm::vec3 d = dps[j].position - p;
        const double dist = double(glm::dot(d, d));
        if (dist < best || (dist == best && j < best_i)) best = dist, best_i = j;
      }
    };
    for (int shell = 0; shell <= k_max_shell; ++shell) {
      // The cells at Chebyshev distance `shell`, clipped to the grid: whole
      // rows on the shell's faces, the two end cells on the rows between.
      const int x0 = std::max(cx - shell, 0), x1 = std::min(cx + shell, dim[0] - 1);
      for (int z = std::max(cz - shell, 0); z <= std::min(cz + shell, dim[2] - 1); ++z)
        for (int y = std::max(cy - shell, 0); y <= std::min(cy + shell, dim[1] - 1); ++y) {
          if (std::abs(z - cz) == shell || std::abs(y - cy) == shell) {
            for (int x = x0; x <= x1; ++x) scan(x, y, z);
          } else {
            if (cx - shell >= 0) scan(cx - shell, y, z);
            if (shell > 0 && cx + shell < dim[0]) scan(cx + shell, y, z);
          }
        }
      // Every DP in a later shell lies outside the cells searched so far, so
      // at least as far away as the nearest face of their box that has cells
      // beyond it (never less than shell * cell): a nearer best is the nearest
      // of all, the same DP a longer search finds.
      if (best_i >= 0 && best < searched_clearance(p, cx, cy, cz, shell)) break;
    }
    if (best_i < 0) {
      if (fallback.empty()) fallback = morton_order(dps);
      while (visited[fallback[fallback_pos]]) ++fallback_pos;
      best_i = fallback[fallback_pos];
    }
    current = std::uint32_t(best_i);
  }
  return order;
}

} // namespace

std::vector<std::uint32_t> point_order(std::span<const DifferentialPoint> dps, PointOrder order) {
  switch (order) {
  case PointOrder::morton: return morton_order(dps);
  case PointOrder::chain: return dps.empty() ? std::vector<std::uint32_t>{} : chain_order(dps);
  case PointOrder::input: break;
  }
  std::vector<std::uint32_t> identity(dps.size());
  std::iota(identity.begin(), identity.end(), 0u);
  return identity;
}

} // namespace dp::detail

// DPs bucketed by position in a uniform grid of cubes (sorted keys, no
// hashing), for the neighbours within one cell size of a point: the
// hierarchy builders' coverage queries. Holds a view of the DPs, not a copy.
#pragma once

#include <dp/differential_point.hpp>

#include <glm/common.hpp>
#include <glm/vec3.hpp>

#include <algorithm>
#include <cstdint>
#include <numeric>
#include <span>
#include <vector>

namespace dp {

class PointGrid {
public:
  // cell > 0: the largest distance a query needs (a coverage radius).
  PointGrid(std::span<const DifferentialPoint> w, float cell) : w_(w), cell_(std::max(cell, 1e-30f)) {
    keys_.resize(w.size());
    order_.resize(w.size());
    std::iota(order_.begin(), order_.end(), 0u);
    for (std::size_t i = 0; i < w.size(); ++i) keys_[i] = key(coord(w[i].position));
    std::sort(order_.begin(), order_.end(), [&](std::uint32_t a, std::uint32_t b) { return keys_[a] < keys_[b]; });
    sorted_.resize(w.size());
    for (std::size_t i = 0; i < w.size(); ++i) sorted_[i] = keys_[order_[i]];
  }
  // f(index) for every point in the 3 x 3 x 3 cells around p.
  template <class F>
  void near(const glm::vec3& p, F&& f) const {
    find(p, [&](std::uint32_t i) {
      f(i);
      return false;
    });
  }
  // The first point in the 3 x 3 x 3 cells around p with pred(index) true;
  // -1 when none.
  template <class Pred>
  std::int64_t find(const glm::vec3& p, Pred&& pred) const {
    const glm::ivec3 c = coord(p);
    for (int dx = -1; dx <= 1; ++dx)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dz = -1; dz <= 1; ++dz) {
          const std::uint64_t k = key(c + glm::ivec3(dx, dy, dz));
          auto [a, b] = std::equal_range(sorted_.begin(), sorted_.end(), k);
          for (auto it = a; it != b; ++it)
            if (const std::uint32_t i = order_[std::size_t(it - sorted_.begin())]; pred(i)) return i;
        }
    return -1;
  }

private:
  glm::ivec3 coord(const glm::vec3& p) const { return glm::ivec3(glm::floor(p / cell_)); }
  static std::uint64_t key(const glm::ivec3& c) {
    return (std::uint64_t(std::uint32_t(c.x) & 0x1fffff) << 42) | (std::uint64_t(std::uint32_t(c.y) & 0x1fffff) << 21) |
           std::uint64_t(std::uint32_t(c.z) & 0x1fffff);
  }
  std::span<const DifferentialPoint> w_;
  float cell_;
  std::vector<std::uint64_t> keys_, sorted_;
  std::vector<std::uint32_t> order_;
};

} // namespace dp

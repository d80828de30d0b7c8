// A sparse uniform 3D grid of point ids, for neighbour queries over DPs.
// Internal to dp_common.
#pragma once

#include <glm/common.hpp>
#include <glm/vec3.hpp>

#include <cstdint>
#include <unordered_map>
#include <vector>

namespace dp::detail {

class SpatialHash {
public:
  explicit SpatialHash(float cell) : cell_(cell > 0.0f ? cell : 1e-30f) {}

  void insert(const glm::vec3& p, std::uint32_t id) { cells_[key(cell_of(p))].push_back(id); }

  // Calls f(id) for every id in the 27 cells around p (a superset of the ids
  // within one cell size of p) until f returns true; returns whether it did.
  template <class F>
  bool any_near(const glm::vec3& p, F&& f) const {
    const glm::ivec3 c = cell_of(p);
    for (int dx = -1; dx <= 1; ++dx)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dz = -1; dz <= 1; ++dz) {
          auto it = cells_.find(key(c + glm::ivec3(dx, dy, dz)));
          if (it == cells_.end()) continue;
          for (std::uint32_t id : it->second)
            if (f(id)) return true;
        }
    return false;
  }

private:
  glm::ivec3 cell_of(const glm::vec3& p) const { return glm::ivec3(glm::floor(p / cell_)); }
  // 21 bits a coordinate: distant cells may share a key, which only adds candidates.
  static std::uint64_t key(const glm::ivec3& c) {
    return (std::uint64_t(std::uint32_t(c.x) & 0x1fffff) << 42) | (std::uint64_t(std::uint32_t(c.y) & 0x1fffff) << 21) |
           std::uint64_t(std::uint32_t(c.z) & 0x1fffff);
  }
  float cell_;
  std::unordered_map<std::uint64_t, std::vector<std::uint32_t>> cells_;
};

} // namespace dp::detail

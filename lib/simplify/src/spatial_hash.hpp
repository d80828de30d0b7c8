// A sparse uniform 3D grid of point ids, for neighbour queries over DPs.
// Internal to dp_simplify. Built once (insert every point, then build()),
// then read only, so any number of threads may query it: the ids sit in one
// array sorted by cell, and an open-addressing table maps a cell to its range,
// so a query is a few probes into flat memory, not a node-based map's.
#pragma once

#include <glm/common.hpp>
#include <glm/vec3.hpp>

#include <algorithm>
#include <cstdint>
#include <vector>

namespace dp::detail {

class SpatialHash {
public:
  explicit SpatialHash(float cell) : cell_(cell > 0.0f ? cell : 1e-30f) {}

  void insert(const glm::vec3& p, std::uint32_t id) { entries_.push_back(Entry{key(cell_of(p)), id}); }
  // Inserts id into the cell of p and the 26 around it, so any_near(x, f, 0)
  // (one cell) finds it from every x within one cell size of p.
  void insert_around(const glm::vec3& p, std::uint32_t id) {
    const glm::ivec3 c = cell_of(p);
    for (int dx = -1; dx <= 1; ++dx)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dz = -1; dz <= 1; ++dz) entries_.push_back(Entry{key(c + glm::ivec3(dx, dy, dz)), id});
  }

  // Sorts the inserted ids by cell (ids of one cell stay in insertion order)
  // and indexes the cells. Call once, after the last insert.
  void build() {
    std::stable_sort(entries_.begin(), entries_.end(), [](const Entry& a, const Entry& b) { return a.key < b.key; });
    ids_.resize(entries_.size());
    std::size_t cells = 0;
    for (std::size_t i = 0; i < entries_.size(); ++i) {
      ids_[i] = entries_[i].id;
      if (i == 0 || entries_[i].key != entries_[i - 1].key) ++cells;
    }
    std::size_t size = 16;
    while (size < 2 * cells) size *= 2;
    mask_ = size - 1;
    slots_.assign(size, Slot{k_empty, 0, 0});
    for (std::size_t i = 0; i < entries_.size();) {
      std::size_t end = i + 1;
      while (end < entries_.size() && entries_[end].key == entries_[i].key) ++end;
      std::size_t s = hash(entries_[i].key);
      while (slots_[s].key != k_empty) s = (s + 1) & mask_;
      slots_[s] = Slot{entries_[i].key, std::uint32_t(i), std::uint32_t(end)};
      i = end;
    }
    entries_.clear();
    entries_.shrink_to_fit();
  }

  // Calls f(id) for every id in the 27 cells around p (a superset of the ids
  // within one cell size of p; with rings = r, the (2r + 1)^3 cells, within r
  // cell sizes) until f returns true; returns whether it did.
  template <class F>
  bool any_near(const glm::vec3& p, F&& f, int rings = 1) const {
    const glm::ivec3 c = cell_of(p);
    for (int dx = -rings; dx <= rings; ++dx)
      for (int dy = -rings; dy <= rings; ++dy)
        for (int dz = -rings; dz <= rings; ++dz) {
          const Slot* slot = find(key(c + glm::ivec3(dx, dy, dz)));
          if (!slot) continue;
          for (std::uint32_t i = slot->begin; i < slot->end; ++i)
            if (f(ids_[i])) return true;
        }
    return false;
  }

private:
  struct Entry {
    std::uint64_t key;
    std::uint32_t id;
  };
  struct Slot {
    std::uint64_t key;
    std::uint32_t begin, end;
  };
  static constexpr std::uint64_t k_empty = UINT64_MAX; // keys use 63 bits

  glm::ivec3 cell_of(const glm::vec3& p) const { return glm::ivec3(glm::floor(p / cell_)); }
  // 21 bits a coordinate: distant cells may share a key, which only adds candidates.
  static std::uint64_t key(const glm::ivec3& c) {
    return (std::uint64_t(std::uint32_t(c.x) & 0x1fffff) << 42) | (std::uint64_t(std::uint32_t(c.y) & 0x1fffff) << 21) |
           std::uint64_t(std::uint32_t(c.z) & 0x1fffff);
  }
  std::size_t hash(std::uint64_t k) const { return std::size_t((k * 0x9E3779B97F4A7C15ull) >> 20) & mask_; }
  const Slot* find(std::uint64_t k) const {
    if (slots_.empty()) return nullptr;
    for (std::size_t s = hash(k);; s = (s + 1) & mask_) {
      if (slots_[s].key == k) return &slots_[s];
      if (slots_[s].key == k_empty) return nullptr;
    }
  }

  float cell_;
  std::vector<Entry> entries_;
  std::vector<std::uint32_t> ids_;
  std::vector<Slot> slots_;
  std::size_t mask_ = 0;
};

} // namespace dp::detail

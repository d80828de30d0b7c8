// What both simplification passes share: the dissimilarity that orders the
// pruning, and the max-heap it orders by. Internal to dp_simplify.
#pragma once

#include <dp/differential_point.hpp>

#include <glm/geometric.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

namespace dp::detail {

// Dissimilarity of two DPs (docs/dp-method.md section 8): curvature values
// relative to their size, principal directions (as lines, switched off near
// umbilics where they are noise), and normals.
inline double dissimilarity(const DifferentialPoint& p, const DifferentialPoint& q, double k0) {
  const double curv = (std::fabs(p.k_u - q.k_u) + std::fabs(p.k_v - q.k_v)) /
                      (std::fabs(p.k_u) + std::fabs(q.k_u) + k0);
  const double cos_dir = double(glm::dot(p.dir_u, q.dir_u));
  const double anisotropy = std::min(std::fabs(p.k_u - p.k_v), std::fabs(q.k_u - q.k_v)) / (std::fabs(p.k_u) + k0);
  const double dir = anisotropy * (1.0 - cos_dir * cos_dir);
  const double normal = 1.0 - double(glm::dot(p.normal, q.normal));
  return curv + dir + normal;
}

// A binary max-heap over DP ids with their keys updatable in place, so
// re-keying a neighbour costs O(log n) and the heap never outgrows the DPs.
// Ties go to the lower id, which keeps the result deterministic. Each slot
// holds its key beside its id, so sifting compares what it has loaded instead
// of looking every key up by id (a cache miss a level on a large tile); the
// keys by id stay too, for key(), which callers ask of neighbouring ids.
class IndexedMaxHeap {
public:
  explicit IndexedMaxHeap(const std::vector<double>& keys) : key_(keys), pos_(keys.size()) {
    heap_.resize(keys.size());
    for (std::uint32_t i = 0; i < keys.size(); ++i) heap_[i] = Slot{keys[i], i}, pos_[i] = i;
    for (std::size_t i = heap_.size() / 2; i-- > 0;) sift_down(i);
  }
  bool empty() const { return heap_.empty(); }
  std::uint32_t pop() {
    const std::uint32_t top = heap_[0].id;
    move(heap_.size() - 1, 0);
    heap_.pop_back();
    pos_[top] = k_absent;
    if (!heap_.empty()) sift_down(0);
    return top;
  }
  bool contains(std::uint32_t id) const { return pos_[id] != k_absent; }
  // The key of an id the heap contains.
  double key(std::uint32_t id) const { return key_[id]; }
  // Re-keys an id the heap contains.
  void update(std::uint32_t id, double key) {
    const std::size_t i = pos_[id];
    const double old = key_[id];
    key_[id] = heap_[i].key = key;
    if (key > old) sift_up(i);
    else sift_down(i);
  }

private:
  struct Slot {
    double key;
    std::uint32_t id;
  };
  static constexpr std::uint32_t k_absent = UINT32_MAX;
  static bool above(const Slot& a, const Slot& b) { return a.key > b.key || (a.key == b.key && a.id < b.id); }
  void move(std::size_t from, std::size_t to) {
    heap_[to] = heap_[from];
    pos_[heap_[to].id] = std::uint32_t(to);
  }
  void sift_up(std::size_t i) {
    const Slot x = heap_[i];
    while (i > 0) {
      const std::size_t parent = (i - 1) / 2;
      if (!above(x, heap_[parent])) break;
      move(parent, i);
      i = parent;
    }
    heap_[i] = x;
    pos_[x.id] = std::uint32_t(i);
  }
  void sift_down(std::size_t i) {
    const Slot x = heap_[i];
    const std::size_t n = heap_.size();
    for (;;) {
      std::size_t child = 2 * i + 1;
      if (child >= n) break;
      if (child + 1 < n && above(heap_[child + 1], heap_[child])) ++child;
      if (!above(heap_[child], x)) break;
      move(child, i);
      i = child;
    }
    heap_[i] = x;
    pos_[x.id] = std::uint32_t(i);
  }
  std::vector<double> key_;
  std::vector<Slot> heap_;
  std::vector<std::uint32_t> pos_;
};

} // namespace dp::detail

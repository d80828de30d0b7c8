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
// Ties go to the lower id, which keeps the result deterministic.
class IndexedMaxHeap {
public:
  explicit IndexedMaxHeap(const std::vector<double>& keys) : key_(keys), pos_(keys.size()) {
    heap_.resize(keys.size());
    for (std::uint32_t i = 0; i < keys.size(); ++i) heap_[i] = i, pos_[i] = i;
    for (std::size_t i = heap_.size() / 2; i-- > 0;) sift_down(i);
  }
  bool empty() const { return heap_.empty(); }
  std::uint32_t pop() {
    const std::uint32_t top = heap_[0];
    move(heap_.size() - 1, 0);
    heap_.pop_back();
    pos_[top] = k_absent;
    if (!heap_.empty()) sift_down(0);
    return top;
  }
  bool contains(std::uint32_t id) const { return pos_[id] != k_absent; }
  double key(std::uint32_t id) const { return key_[id]; }
  void update(std::uint32_t id, double key) {
    const double old = key_[id];
    key_[id] = key;
    if (key > old) sift_up(pos_[id]);
    else sift_down(pos_[id]);
  }

private:
  static constexpr std::uint32_t k_absent = UINT32_MAX;
  bool above(std::uint32_t a, std::uint32_t b) const { return key_[a] > key_[b] || (key_[a] == key_[b] && a < b); }
  void move(std::size_t from, std::size_t to) {
    heap_[to] = heap_[from];
    pos_[heap_[to]] = std::uint32_t(to);
  }
  void sift_up(std::size_t i) {
    const std::uint32_t id = heap_[i];
    while (i > 0) {
      const std::size_t parent = (i - 1) / 2;
      if (!above(id, heap_[parent])) break;
      move(parent, i);
      i = parent;
    }
    heap_[i] = id;
    pos_[id] = std::uint32_t(i);
  }
  void sift_down(std::size_t i) {
    const std::uint32_t id = heap_[i];
    const std::size_t n = heap_.size();
    for (;;) {
      std::size_t child = 2 * i + 1;
      if (child >= n) break;
      if (child + 1 < n && above(heap_[child + 1], heap_[child])) ++child;
      if (!above(heap_[child], id)) break;
      move(child, i);
      i = child;
    }
    heap_[i] = id;
    pos_[id] = std::uint32_t(i);
  }
  std::vector<double> key_;
  std::vector<std::uint32_t> heap_, pos_;
};

} // namespace dp::detail

// PointIndex on nanoflann's single-index k-d tree.
#include "point_index.hpp"

#include <glm/common.hpp>
#include <nanoflann.hpp>

#include <algorithm>
#include <numeric>

namespace dp::mesh_detail {
namespace {

struct Adaptor {
  const std::vector<glm::dvec3>* points;
  std::size_t kdtree_get_point_count() const { return points->size(); }
  double kdtree_get_pt(std::size_t i, std::size_t dim) const { return (*points)[i][static_cast<int>(dim)]; }
  template <class B>
  bool kdtree_get_bbox(B&) const { return false; }
};

using Tree = nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<double, Adaptor>, Adaptor, 3, std::uint32_t>;

// The bits of v (< 1024) spread to every third bit.
std::uint64_t spread(std::uint64_t v) {
  v = (v | (v << 16)) & 0x030000FF;
  v = (v | (v << 8)) & 0x0300F00F;
  v = (v | (v << 4)) & 0x030C30C3;
  v = (v | (v << 2)) & 0x09249249;
  return v;
}

// nanoflann's result-set interface, appending straight to the caller's
// Neighbour buffer (no intermediate vector of pairs to copy from).
struct WithinSet {
  double radius2;
  std::vector<Neighbour>& out;
  void init() { out.clear(); }
  std::size_t size() const { return out.size(); }
  bool full() const { return true; }
  bool addPoint(double d2, std::uint32_t i) {
    if (d2 < radius2) out.push_back({i, d2});
    return true;
  }
  double worstDist() const { return radius2; }
};

} // namespace

std::vector<std::uint32_t> locality_order(const std::vector<glm::dvec3>& points) {
  std::vector<std::uint32_t> order(points.size());
  std::iota(order.begin(), order.end(), 0u);
  if (points.empty()) return order;
  glm::dvec3 lo = points.front(), hi = lo;
  for (const glm::dvec3& p : points) lo = glm::min(lo, p), hi = glm::max(hi, p);
  const glm::dvec3 scale = 1023.0 / glm::max(hi - lo, glm::dvec3(1e-300));
  std::vector<std::uint64_t> key(points.size());
  for (std::size_t i = 0; i < points.size(); ++i) {
    const glm::dvec3 c = glm::clamp((points[i] - lo) * scale, 0.0, 1023.0);
    key[i] = spread(std::uint64_t(c.x)) | spread(std::uint64_t(c.y)) << 1 | spread(std::uint64_t(c.z)) << 2;
  }
  std::sort(order.begin(), order.end(), [&](std::uint32_t a, std::uint32_t b) { return key[a] < key[b] || (key[a] == key[b] && a < b); });
  return order;
}

struct PointIndex::Impl {
  Adaptor adaptor;
  Tree tree;
  explicit Impl(const std::vector<glm::dvec3>& p) : adaptor{&p}, tree(3, adaptor, nanoflann::KDTreeSingleIndexAdaptorParams(16)) {
    tree.buildIndex();
  }
};

PointIndex::PointIndex(const std::vector<glm::dvec3>& points) : impl_(std::make_unique<Impl>(points)) {}
PointIndex::~PointIndex() = default;

void PointIndex::within(const glm::dvec3& p, double radius, std::vector<Neighbour>& out) const {
  const double q[3] = {p.x, p.y, p.z};
  WithinSet set{radius * radius, out};
  set.init();
  impl_->tree.findNeighbors(set, q, nanoflann::SearchParams(32, 0.0f, false));
}

void PointIndex::nearest(const glm::dvec3& p, std::size_t k, std::vector<Neighbour>& out) const {
  k = std::min(k, impl_->adaptor.points->size());
  thread_local std::vector<std::uint32_t> idx;
  thread_local std::vector<double> d2;
  idx.resize(k);
  d2.resize(k);
  const double q[3] = {p.x, p.y, p.z};
  const std::size_t n = k == 0 ? 0 : impl_->tree.knnSearch(q, k, idx.data(), d2.data());
  out.clear();
  for (std::size_t i = 0; i < n; ++i) out.push_back({idx[i], d2[i]});
}

} // namespace dp::mesh_detail

// PointIndex on nanoflann's single-index k-d tree.
#include "point_index.hpp"

#include <glm/common.hpp>
#include <glm/gtc/type_ptr.hpp>
#include <nanoflann.hpp>

#include <dp/parallel.hpp>

#include <algorithm>
#include <array>
#include <numeric>

namespace dp::mesh_detail {
namespace {

struct Adaptor {
  const std::vector<glm::dvec3>* points;
  std::size_t kdtree_get_point_count() const { return points->size(); }
  // value_ptr, not glm's operator[] (a switch on the component): the tree's
  // build reads every coordinate this way several times a level.
  double kdtree_get_pt(std::size_t i, std::size_t dim) const { return glm::value_ptr((*points)[i])[dim]; }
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

} // namespace

std::vector<std::uint32_t> locality_order(const std::vector<glm::dvec3>& points) {
  std::vector<std::uint32_t> order(points.size());
  std::iota(order.begin(), order.end(), 0u);
  if (points.empty()) return order;
  glm::dvec3 lo = points.front(), hi = lo;
  for (const glm::dvec3& p : points) lo = glm::min(lo, p), hi = glm::max(hi, p);
  const glm::dvec3 scale = 1023.0 / glm::max(hi - lo, glm::dvec3(1e-300));
  // The 30-bit key above the 32-bit index: one integer sort, key then index.
  std::vector<std::uint64_t> key(points.size());
  for (std::size_t i = 0; i < points.size(); ++i) {
    const glm::dvec3 c = glm::clamp((points[i] - lo) * scale, 0.0, 1023.0);
    const std::uint64_t morton = spread(std::uint64_t(c.x)) | spread(std::uint64_t(c.y)) << 1 | spread(std::uint64_t(c.z)) << 2;
    key[i] = morton << 32 | i;
  }
  std::sort(key.begin(), key.end());
  for (std::size_t i = 0; i < key.size(); ++i) order[i] = std::uint32_t(key[i]);
  return order;
}

namespace {

// Parts of at least this many points each: a set of 2 * k_part_points or more
// is split at coordinate medians into 2, 4 or 8 parts, one tree each, built
// on threads. nanoflann 1.4 builds a tree on one thread, and that build was
// half of a 37,706-vertex mesh's instructions, serial ahead of the parallel
// fits; queries pay a few percent for the parts' borders (urban.las, 2 parts:
// 4% more instructions in all). The split depends on the points only, never
// on the thread count.
constexpr std::size_t k_part_points = 4096;
constexpr std::size_t k_max_parts = 8;

struct Part {
  std::vector<glm::dvec3> points;     // the part's points (a copy; empty when the part is the whole set)
  std::vector<std::uint32_t> ids;     // the set's index of each; empty for the whole set
  glm::dvec3 lo{0.0}, hi{0.0};        // bounds
  Adaptor adaptor{nullptr};
  std::unique_ptr<Tree> tree;

  std::uint32_t id(std::uint32_t local) const { return ids.empty() ? local : ids[local]; }
  double distance2_to(const glm::dvec3& p) const {
    const glm::dvec3 d = glm::max(glm::max(lo - p, p - hi), glm::dvec3(0.0));
    return glm::dot(d, d);
  }
};

// nanoflann's result-set interface, appending straight to the caller's
// Neighbour buffer (no intermediate vector of pairs to copy from), in the
// set's indices.
struct WithinSet {
  double radius2;
  std::vector<Neighbour>& out;
  const Part& part;
  std::size_t size() const { return out.size(); }
  bool full() const { return true; }
  bool addPoint(double d2, std::uint32_t i) {
    if (d2 < radius2) out.push_back({part.id(i), d2});
    return true;
  }
  double worstDist() const { return radius2; }
};

// ids split at the median along the longest side of their bounds (ties by
// index, so the split is the same on every run) until `parts` ranges remain.
void split_ids(const std::vector<glm::dvec3>& points, std::uint32_t* first, std::uint32_t* last, std::size_t parts,
               std::vector<std::vector<std::uint32_t>>& out) {
  if (parts <= 1) {
    std::sort(first, last); // input order within a part: the estimator's is Morton order
    out.emplace_back(first, last);
    return;
  }
  glm::dvec3 lo = points[*first], hi = lo;
  for (const std::uint32_t* i = first; i != last; ++i) lo = glm::min(lo, points[*i]), hi = glm::max(hi, points[*i]);
  const glm::dvec3 span = hi - lo;
  const int axis = span.x >= span.y && span.x >= span.z ? 0 : (span.y >= span.z ? 1 : 2);
  std::uint32_t* mid = first + (last - first) / 2;
  std::nth_element(first, mid, last, [&](std::uint32_t a, std::uint32_t b) {
    const double ca = points[a][axis], cb = points[b][axis];
    return ca < cb || (ca == cb && a < b);
  });
  split_ids(points, first, mid, parts / 2, out);
  split_ids(points, mid, last, parts / 2, out);
}

} // namespace

struct PointIndex::Impl {
  std::vector<Part> parts;
  std::size_t size = 0;

  explicit Impl(const std::vector<glm::dvec3>& p) : size(p.size()) {
    std::size_t count = 1;
    while (count < k_max_parts && p.size() >= 2 * count * k_part_points) count *= 2;
    parts.resize(count);
    if (count == 1) {
      parts[0].adaptor.points = &p;
    } else {
      std::vector<std::uint32_t> all(p.size());
      std::iota(all.begin(), all.end(), 0u);
      std::vector<std::vector<std::uint32_t>> ids;
      split_ids(p, all.data(), all.data() + all.size(), count, ids);
      for (std::size_t k = 0; k < count; ++k) {
        parts[k].ids = std::move(ids[k]);
        parts[k].points.reserve(parts[k].ids.size());
        for (std::uint32_t i : parts[k].ids) parts[k].points.push_back(p[i]);
        parts[k].adaptor.points = &parts[k].points;
      }
    }
    dp::parallel_for(count, default_thread_count(), [&](std::size_t k) {
      Part& part = parts[k];
      const std::vector<glm::dvec3>& q = *part.adaptor.points;
      if (!q.empty()) part.lo = q.front(), part.hi = q.front();
      for (const glm::dvec3& v : q) part.lo = glm::min(part.lo, v), part.hi = glm::max(part.hi, v);
      part.tree = std::make_unique<Tree>(3, part.adaptor, nanoflann::KDTreeSingleIndexAdaptorParams(16));
      part.tree->buildIndex();
    });
  }
};

PointIndex::PointIndex(const std::vector<glm::dvec3>& points) : impl_(std::make_unique<Impl>(points)) {}
PointIndex::~PointIndex() = default;

void PointIndex::within(const glm::dvec3& p, double radius, std::vector<Neighbour>& out) const {
  const double q[3] = {p.x, p.y, p.z};
  out.clear();
  for (const Part& part : impl_->parts) {
    if (!(part.distance2_to(p) < radius * radius)) continue;
    WithinSet set{radius * radius, out, part};
    part.tree->findNeighbors(set, q, nanoflann::SearchParams(32, 0.0f, false));
  }
}

void PointIndex::nearest(const glm::dvec3& p, std::size_t k, std::vector<Neighbour>& out) const {
  k = std::min(k, impl_->size);
  out.clear();
  if (k == 0) return;
  thread_local std::vector<std::uint32_t> idx;
  thread_local std::vector<double> d2;
  const double q[3] = {p.x, p.y, p.z};
  // The parts nearest the point first; a part whose bounds lie beyond the
  // k-th distance found so far cannot improve it.
  std::array<std::pair<double, std::size_t>, k_max_parts> by_distance;
  const std::size_t count = impl_->parts.size();
  for (std::size_t i = 0; i < count; ++i) by_distance[i] = {impl_->parts[i].distance2_to(p), i};
  std::sort(by_distance.begin(), by_distance.begin() + static_cast<std::ptrdiff_t>(count));
  for (std::size_t j = 0; j < count; ++j) {
    if (out.size() == k && !(by_distance[j].first < out.back().distance2)) break;
    const Part& part = impl_->parts[by_distance[j].second];
    const std::size_t want = std::min(k, part.adaptor.points->size());
    idx.resize(want), d2.resize(want);
    const std::size_t n = want == 0 ? 0 : part.tree->knnSearch(q, want, idx.data(), d2.data());
    for (std::size_t i = 0; i < n; ++i) out.push_back({part.id(idx[i]), d2[i]});
    if (count > 1) {
      std::sort(out.begin(), out.end(), [](const Neighbour& a, const Neighbour& b) {
        return a.distance2 < b.distance2 || (a.distance2 == b.distance2 && a.index < b.index);
      });
      if (out.size() > k) out.resize(k);
    }
  }
}

} // namespace dp::mesh_detail

#include <dp/lod_select.hpp>

#include <glm/common.hpp>
#include <glm/geometric.hpp>
#include <glm/trigonometric.hpp>

#include <algorithm>
#include <cmath>

namespace dp {
namespace {

struct Ranked {
  std::uint32_t node;
  double error;    // pixels
  double distance; // eye to box
  double offaxis;  // 1 - cos(angle between the view direction and the box centre)
};

// Larger error first; then nearer; then more central; then table order.
bool before(const Ranked& a, const Ranked& b) {
  if (a.error != b.error) return a.error > b.error;
  if (a.distance != b.distance) return a.distance < b.distance;
  if (a.offaxis != b.offaxis) return a.offaxis < b.offaxis;
  return a.node < b.node;
}

double box_distance(const ChunkInfo& c, const glm::dvec3& eye) {
  const glm::dvec3 lo(c.bounds_min), hi(c.bounds_max);
  return glm::length(glm::max(glm::dvec3(0.0), glm::max(lo - eye, eye - hi)));
}

bool visible_in(const ChunkInfo& c, const Frustum& frustum, const Camera& camera) {
  const glm::dvec3 lo(c.bounds_min), hi(c.bounds_max);
  return !box_outside_frustum(frustum, lo, hi) && !cone_faces_away(lo, hi, glm::dvec3(c.cone_axis), c.cone_cos, camera.eye);
}

class Selector {
public:
  Selector(std::span<const ChunkInfo> nodes, const Camera& camera, double viewport_height)
      : nodes_(nodes), camera_(camera), height_(viewport_height), frustum_(make_frustum(camera)),
        forward_(glm::normalize(camera.target - camera.eye)) {}

  bool visible(const ChunkInfo& c) const { return visible_in(c, frustum_, camera_); }
  bool in_frustum(const ChunkInfo& c) const {
    return !box_outside_frustum(frustum_, glm::dvec3(c.bounds_min), glm::dvec3(c.bounds_max));
  }
  Ranked rank(std::uint32_t i) const {
    const ChunkInfo& c = nodes_[i];
    const glm::dvec3 to = 0.5 * (glm::dvec3(c.bounds_min) + glm::dvec3(c.bounds_max)) - camera_.eye;
    const double len = glm::length(to);
    return {i, projected_error_pixels(c, camera_, height_), box_distance(c, camera_.eye),
            len > 0 ? 1.0 - glm::dot(to / len, forward_) : 0.0};
  }

private:
  std::span<const ChunkInfo> nodes_;
  const Camera& camera_;
  double height_;
  Frustum frustum_;
  glm::dvec3 forward_;
};

bool over(std::uint64_t value, std::uint64_t limit) { return limit > 0 && value > limit; }

} // namespace

bool node_visible(const ChunkInfo& node, const Camera& camera) { return visible_in(node, make_frustum(camera), camera); }

bool node_in_frustum(const ChunkInfo& node, const Camera& camera) {
  return !box_outside_frustum(make_frustum(camera), glm::dvec3(node.bounds_min), glm::dvec3(node.bounds_max));
}

double projected_error_pixels(const ChunkInfo& node, const Camera& camera, double viewport_height) {
  if (!(node.geometric_error > 0.0f)) return 0.0;
  // An eye inside the box counts as at the near plane: finite, and larger
  // than any node's seen from outside at that distance.
  const double d = std::max(box_distance(node, camera.eye), std::max(camera.z_near, 1e-12));
  const double focal = 0.5 * viewport_height / std::tan(0.5 * glm::radians(camera.fov_y_degrees));
  return double(node.geometric_error) / d * focal;
}

Selection select_nodes(std::span<const ChunkInfo> nodes, const Camera& camera, double viewport_height,
                       const SelectionParams& params) {
  const Selector s(nodes, camera, viewport_height);
  Selection out;
  // heap: still to consider; kept: final members of the cut; back: members
  // facing away, fetched right after their siblings (a parent is replaced
  // only once all its children are held, cut_draw.hpp).
  std::vector<Ranked> heap, kept, back;
  const auto heap_order = [](const Ranked& a, const Ranked& b) { return before(b, a); };
  // A node in the frustum but facing away stays in the cut unrefined: the
  // back of an open surface shows through its openings (a teapot's rim, its
  // spout), and dropping it leaves holes there; elsewhere it is hidden.
  const auto add = [&](std::uint32_t i, std::vector<Ranked>& to) {
    if (!s.in_frustum(nodes[i])) return false;
    (s.visible(nodes[i]) ? to : back).push_back(s.rank(i));
    return true;
  };
  for (std::uint32_t i = 0; i < nodes.size() && nodes[i].level == 0; ++i) add(i, heap);
  std::sort(heap.begin(), heap.end(), before);
  std::sort(back.begin(), back.end(), before);
  for (const std::vector<Ranked>* v : {&heap, &back})
    for (const Ranked& r : *v) {
      out.fetch.push_back(r.node);
      out.dps += nodes[r.node].dp_count;
      out.bytes += nodes[r.node].payload_bytes;
    }
  kept = std::move(back);
  back.clear();
  std::make_heap(heap.begin(), heap.end(), heap_order);
  while (!heap.empty()) {
    std::pop_heap(heap.begin(), heap.end(), heap_order);
    const Ranked top = heap.back();
    heap.pop_back();
    const ChunkInfo& c = nodes[top.node];
    if (top.error <= params.sse_pixels || c.child_count == 0) {
      kept.push_back(top);
      continue;
    }
    std::vector<Ranked> children;
    const std::size_t back_before = back.size();
    std::uint64_t dps = out.dps - c.dp_count, bytes = out.bytes - c.payload_bytes;
    for (std::uint32_t k = c.first_child; k < c.first_child + c.child_count; ++k)
      if (add(k, children)) {
        dps += nodes[k].dp_count;
        bytes += nodes[k].payload_bytes;
      }
    if (over(dps, params.max_dps) || over(bytes, params.max_bytes)) {
      out.budget_limited = true;
      back.resize(back_before);
      kept.push_back(top);
      continue;
    }
    out.dps = dps;
    out.bytes = bytes;
    std::sort(children.begin(), children.end(), before);
    for (const Ranked& r : children) {
      out.fetch.push_back(r.node);
      heap.push_back(r);
      std::push_heap(heap.begin(), heap.end(), heap_order);
    }
    std::sort(back.begin() + std::ptrdiff_t(back_before), back.end(), before);
    for (std::size_t k = back_before; k < back.size(); ++k) {
      out.fetch.push_back(back[k].node);
      kept.push_back(back[k]);
    }
    back.resize(back_before);
  }
  // The cut in fetch order.
  std::vector<std::uint32_t> position(nodes.size(), 0);
  for (std::uint32_t k = 0; k < out.fetch.size(); ++k) position[out.fetch[k]] = k;
  std::sort(kept.begin(), kept.end(), [&](const Ranked& a, const Ranked& b) { return position[a.node] < position[b.node]; });
  for (const Ranked& r : kept) {
    out.cut.push_back(r.node);
    out.worst_error_pixels = std::max(out.worst_error_pixels, r.error);
  }
  return out;
}

} // namespace dp

#include <dp/edges.hpp>
#include <dp/geometry.hpp>
#include <dp/sampling.hpp>

#include <glm/common.hpp>
#include <glm/vec2.hpp>
#include <glm/geometric.hpp>

#include <algorithm>
#include <cmath>
#include <set>

namespace dp {
namespace {

// One side of a patch sampled at k_edge_segments + 1 points.
struct Side {
  std::vector<glm::dvec3> p, n;
  glm::dvec3 lo{0.0}, hi{0.0};
  bool degenerate = false;
};

Side sample_side(const Patch& patch, int side, double tol) {
  Side s;
  for (int i = 0; i <= k_edge_segments; ++i) {
    const double t = double(i) / k_edge_segments;
    const double u = side == 0 ? patch.u0 : side == 1 ? patch.u1 : patch.u0 + t * (patch.u1 - patch.u0);
    const double v = side == 2 ? patch.v0 : side == 3 ? patch.v1 : patch.v0 + t * (patch.v1 - patch.v0);
    Result<SurfaceFrame> f = surface_frame(patch, u, v, 1);
    s.p.push_back(evaluate(patch, u, v).p);
    s.n.push_back(f ? f.value().normal : glm::dvec3(0.0));
  }
  s.lo = s.hi = s.p[0];
  for (const glm::dvec3& x : s.p) s.lo = glm::min(s.lo, x), s.hi = glm::max(s.hi, x);
  s.degenerate = glm::length(s.hi - s.lo) <= tol;
  s.lo -= glm::dvec3(tol), s.hi += glm::dvec3(tol);
  return s;
}

bool in_box(const glm::dvec3& x, const glm::dvec3& lo, const glm::dvec3& hi) {
  return x.x >= lo.x && x.y >= lo.y && x.z >= lo.z && x.x <= hi.x && x.y <= hi.y && x.z <= hi.z;
}

// Squared distance from x to segment ab and the parameter of the nearest point.
double segment_distance2(const glm::dvec3& x, const glm::dvec3& a, const glm::dvec3& b, double& t) {
  const glm::dvec3 ab = b - a;
  const double len2 = glm::dot(ab, ab);
  t = len2 > 0.0 ? std::clamp(glm::dot(x - a, ab) / len2, 0.0, 1.0) : 0.0;
  const glm::dvec3 d = x - (a + t * ab);
  return glm::dot(d, d);
}

enum class PointKind { open, crease, shared };

// What side `self` (patch self / 4) meets at point i: nothing (open), a side
// running along it whose normal turns by more than the crease angle there, or a
// smooth neighbour.
PointKind classify(const std::vector<Side>& sides, std::size_t self, std::size_t i, double tol, double cos_crease,
                   std::set<std::size_t>& neighbour_patches) {
  const glm::dvec3 x = sides[self].p[i];
  const std::vector<glm::dvec3>& own = sides[self].p;
  const glm::dvec3 along = own[std::min(i + 1, own.size() - 1)] - own[i > 0 ? i - 1 : 0];
  double best = tol * tol;
  glm::dvec3 other_normal(0.0);
  bool found = false;
  for (std::size_t o = 0; o < sides.size(); ++o) {
    if (o == self || sides[o].degenerate || !in_box(x, sides[o].lo, sides[o].hi)) continue;
    for (int k = 0; k < k_edge_segments; ++k) {
      double t = 0.0;
      const double d2 = segment_distance2(x, sides[o].p[k], sides[o].p[k + 1], t);
      if (d2 > best) continue;
      // Only a side running along this one shares it: a side that merely
      // crosses it (a spout's open end crossing the body's seam) does not.
      const glm::dvec3 seg = sides[o].p[k + 1] - sides[o].p[k];
      if (std::fabs(glm::dot(seg, along)) < 0.9 * glm::length(seg) * glm::length(along)) continue;
      best = d2;
      found = true;
      other_normal = glm::mix(sides[o].n[k], sides[o].n[k + 1], t);
      neighbour_patches.insert(o / 4);
    }
  }
  if (!found) return PointKind::open;
  const glm::dvec3 n = sides[self].n[i];
  const double len = glm::length(n) * glm::length(other_normal);
  return len > 0.0 && glm::dot(n, other_normal) >= cos_crease * len ? PointKind::shared : PointKind::crease;
}

// Appends the runs of clipping segments of side s (a segment clips when
// either end does) as curves, their indices to `ids`.
void add_curves(const Side& s, const std::vector<bool>& clips, std::vector<ClipCurve>& curves,
                std::vector<std::uint32_t>& ids) {
  ClipCurve c;
  auto flush = [&] {
    if (c.points.size() >= 2) {
      c.box_min = c.box_max = c.points[0];
      for (const glm::dvec3& x : c.points) c.box_min = glm::min(c.box_min, x), c.box_max = glm::max(c.box_max, x);
      ids.push_back(std::uint32_t(curves.size()));
      curves.push_back(std::move(c));
    }
    c = ClipCurve{};
  };
  for (int k = 0; k < k_edge_segments; ++k) {
    if (clips[std::size_t(k)] || clips[std::size_t(k) + 1]) {
      if (c.points.empty()) c.points.push_back(s.p[std::size_t(k)]);
      c.points.push_back(s.p[std::size_t(k) + 1]);
    } else {
      flush();
    }
  }
  flush();
}

} // namespace

EdgeSet find_clip_edges(const Model& model, double crease_degrees) {
  EdgeSet out;
  out.crease_degrees = crease_degrees;
  const std::size_t patches = model.patches.size();
  const double tol = 1e-4 * control_bounds(model).diagonal();
  const double cos_crease = std::cos(crease_degrees * 3.14159265358979323846 / 180.0);
  std::vector<Side> sides;
  for (const Patch& p : model.patches)
    for (int s = 0; s < 4; ++s) sides.push_back(sample_side(p, s, tol));
  std::vector<std::vector<std::uint32_t>> own(patches);
  std::vector<std::set<std::size_t>> neighbours(patches);
  for (std::size_t si = 0; si < sides.size(); ++si) {
    if (sides[si].degenerate) continue;
    std::vector<bool> clips(std::size_t(k_edge_segments) + 1);
    for (std::size_t i = 0; i < clips.size(); ++i) {
      const PointKind kind = classify(sides, si, i, tol, cos_crease, neighbours[si / 4]);
      clips[i] = kind != PointKind::shared;
      ++(kind == PointKind::open ? out.open_points : kind == PointKind::crease ? out.crease_points : out.shared_points);
    }
    // A lone clipping point among shared ones is a corner where sides of
    // other patches meet this one, not an edge: dropped.
    std::vector<bool> kept = clips;
    for (std::size_t i = 0; i < clips.size(); ++i)
      if (clips[i] && (i == 0 || !clips[i - 1]) && (i + 1 == clips.size() || !clips[i + 1])) kept[i] = false;
    add_curves(sides[si], kept, out.curves, own[si / 4]);
  }
  out.patch_curves.resize(patches);
  for (std::size_t p = 0; p < patches; ++p) {
    neighbours[p].insert(p);
    for (std::size_t q : neighbours[p])
      out.patch_curves[p].insert(out.patch_curves[p].end(), own[q].begin(), own[q].end());
  }
  return out;
}

namespace {

// Shortens the four extents of a rectangle centred at the tangent-plane
// origin to where its centre lines cross segment (a, b), given in tangent
// coordinates (x, y) and height z over the plane. A crossing that stands
// higher over the plane than its distance along it is another sheet of the
// surface seen through the plane (the far side of a curled lip), not the
// edge the rectangle runs into: it is skipped.
void cut_by_segment(const glm::dvec3& a, const glm::dvec3& b, double ext[4]) {
  for (int axis = 0; axis < 2; ++axis) {
    const double ay = axis == 0 ? a.y : a.x, by = axis == 0 ? b.y : b.x; // across the centre line
    const double ax = axis == 0 ? a.x : a.y, bx = axis == 0 ? b.x : b.y; // along it
    if ((ay > 0.0 && by > 0.0) || (ay < 0.0 && by < 0.0) || ay == by) continue;
    const double t = ay / (ay - by);
    const double x = ax + t * (bx - ax), z = a.z + t * (b.z - a.z);
    if (std::fabs(z) > std::fabs(x)) continue;
    double& e = ext[2 * axis + (x >= 0.0 ? 0 : 1)];
    e = std::min(e, std::fabs(x));
  }
}

} // namespace

std::size_t clip_to_edges(const EdgeSet& edges, std::size_t patch, const glm::dvec3& origin,
                          std::span<DifferentialPoint> dps) {
  if (patch >= edges.patch_curves.size() || edges.patch_curves[patch].empty()) return 0;
  std::size_t clipped = 0;
  for (DifferentialPoint& dp : dps) {
    const glm::dvec3 c = origin + glm::dvec3(dp.position);
    const glm::dvec3 u(dp.dir_u), v(dp.dir_v), n(dp.normal);
    const double lu = dp.lambda_u, lv = dp.lambda_v, reach = std::hypot(lu, lv);
    double ext[4] = {lu, lu, lv, lv};
    for (std::uint32_t id : edges.patch_curves[patch]) {
      const ClipCurve& curve = edges.curves[id];
      if (!in_box(c, curve.box_min - glm::dvec3(reach), curve.box_max + glm::dvec3(reach))) continue;
      for (std::size_t k = 0; k + 1 < curve.points.size(); ++k) {
        const glm::dvec3 a = curve.points[k] - c, b = curve.points[k + 1] - c;
        if (std::min(glm::length(a), glm::length(b)) > reach + glm::length(b - a)) continue;
        cut_by_segment({glm::dot(a, u), glm::dot(a, v), glm::dot(a, n)}, {glm::dot(b, u), glm::dot(b, v), glm::dot(b, n)},
                       ext);
      }
    }
    dp.clip[0] = dp.clip[1] = 0;
    for (int s = 0; s < 4; ++s) {
      const double lambda = s < 2 ? lu : lv;
      set_clip_code(dp, RectSide(s), clip_code_for(float(ext[s] + 0.03 * lambda), float(lambda)));
    }
    clipped += is_clipped(dp) ? 1 : 0;
  }
  return clipped;
}

} // namespace dp

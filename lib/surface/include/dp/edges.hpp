// Where a model's surface ends or creases, and the DP rectangles clipped
// there (docs/dp-method.md, section 7).
//
// A patch side is a clipping edge at a point when no other patch side passes
// within the match tolerance of it (an open boundary: a lid rim, a spout's
// end), or when one does but the two surfaces' normals there differ by more
// than the crease angle (a crease: the knob's rim, a box's corners). Sides
// collapsed to a point (poles) are never edges. A DP whose rectangle crosses
// such an edge has the crossing sides cut back to it (clip_code in
// differential_point.hpp), so the rectangle stops at the edge instead of
// drawing past it.
#pragma once

#include <dp/differential_point.hpp>
#include <dp/patch.hpp>

#include <glm/vec3.hpp>

#include <cstdint>
#include <span>
#include <vector>

namespace dp {

// Normals that turn by more than this across a shared patch side make it a
// crease. 30 degrees: the teapot's smooth seams turn by under 1 degree, its
// knob and rim creases by 50 to 90, and a rectangle spanning a 30 degree
// fold already stands off the far sheet by a quarter of its width.
inline constexpr double k_default_crease_degrees = 30.0;

// Samples along each patch side when edges are found (a quarter circle of
// radius r is followed to within 1.2e-4 r).
inline constexpr int k_edge_segments = 64;

// A polyline along a clipping edge, in the coordinates of the model it was
// found on.
struct ClipCurve {
  std::vector<glm::dvec3> points;
  glm::dvec3 box_min{0.0}, box_max{0.0};
};

struct EdgeSet {
  double crease_degrees = k_default_crease_degrees;
  // Per patch: the clipping curves that may cut its DPs (its own edges and
  // those of the patches it shares a side with), as indices into curves.
  std::vector<std::vector<std::uint32_t>> patch_curves;
  std::vector<ClipCurve> curves;
  std::uint64_t open_points = 0, crease_points = 0, shared_points = 0; // side samples by kind
};

// Finds the clipping edges of every patch of the model. Tolerance for two
// sides to meet: 1e-4 of the control-point bounding-box diagonal. Cost:
// O((patches * k_edge_segments)^2) in the worst case, pruned by side bounding boxes.
EdgeSet find_clip_edges(const Model& model, double crease_degrees = k_default_crease_degrees);

// Sets the clip codes of dps, DPs of patch `patch` of the model edges was
// found on, whose positions are relative to `origin` (model coordinates =
// origin + position). Their half-widths must be final (codes are fractions
// of them). Each side of a rectangle whose centre line meets a clipping
// curve within the half-width is cut to reach it, plus 3% of the half-width
// of slack (the coverage reserve), rounded outward to the code's 1/15 steps,
// so the clipped rectangle never falls short of the edge. Returns the
// number of DPs clipped.
std::size_t clip_to_edges(const EdgeSet& edges, std::size_t patch, const glm::dvec3& origin,
                          std::span<DifferentialPoint> dps);

} // namespace dp

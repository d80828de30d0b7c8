// Choosing what to draw and fetch from a store's hierarchy (format 1.3,
// store.hpp) for one camera: the one selection the server runs for each
// session's View and a client runs when it pulls nodes itself.
//
// Starting from the roots, the node with the largest projected error is
// replaced by its children while that error exceeds the pixel threshold and
// the budget allows; nodes outside the frustum are dropped, with everything
// below them; a node facing away (normal cone) is kept in the cut but never
// refined, and fetched right after its siblings: the back of an open surface
// shows through its openings (the teapot's rim and spout), so dropping it
// leaves holes there, and elsewhere it is hidden, so its coarsest node does. Among equal errors the nearer
// node, then the one nearer the view's centre, goes first. A single-level
// store (every node a root and a leaf) selects its visible chunks.
#pragma once

#include <dp/camera.hpp>
#include <dp/store.hpp>

#include <cstdint>
#include <span>
#include <vector>

namespace dp {

struct SelectionParams {
  // A node is refined while its geometric error projects to more than this
  // many pixels (1: no DP stands a pixel off the surface it replaces).
  double sse_pixels = 1.0;
  // Budget of the cut (what is drawn at once): DPs and payload bytes; 0 is
  // no limit. The visible roots are always selected, whatever they cost.
  std::uint64_t max_dps = 0;
  std::uint64_t max_bytes = 0;
};

struct Selection {
  // Nodes to draw: on every root-to-leaf path exactly one, unless a node on
  // the path is outside the frustum (then none). In fetch order.
  std::vector<std::uint32_t> cut;
  // Every node the selection passed through, coarse to fine in the order to
  // send them: the cut and the ancestors it replaced (drawn until their
  // children arrive).
  std::vector<std::uint32_t> fetch;
  double worst_error_pixels = 0; // largest projected error in the cut
  std::uint64_t dps = 0, bytes = 0; // of the cut
  bool budget_limited = false;   // a node over the threshold stayed for the budget
};

// Projected geometric error of a node in pixels at a viewport of the given
// height: its error over the distance from the eye to its box (at least the
// near plane's, so finite), at the camera's focal length; 0 for error 0.
double projected_error_pixels(const ChunkInfo& node, const Camera& camera, double viewport_height_pixels);

// Whether the selection refines a node for the camera: its box meets the
// view frustum and its normal cone does not face away from the eye.
bool node_visible(const ChunkInfo& node, const Camera& camera);

// Whether the selection keeps a node at all: its box meets the view frustum.
bool node_in_frustum(const ChunkInfo& node, const Camera& camera);

// The cut and fetch order for the camera (in the store's frame: relative to
// its origin). nodes: a valid hierarchy (check_hierarchy). viewport_height > 0.
Selection select_nodes(std::span<const ChunkInfo> nodes, const Camera& camera, double viewport_height_pixels,
                       const SelectionParams& params);

} // namespace dp

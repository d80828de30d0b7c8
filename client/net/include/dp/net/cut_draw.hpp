// What a client draws of a selection (dp::select_nodes) over the nodes it
// holds, and which nodes it still wants. The rule, on the selection's tree
// (the fetch set: the cut and the ancestors it refines):
//  - a cut node is drawn when held; when not, held descendants that together
//    cover it (those outside the frustum need nothing) stand in for it (after zooming out),
//    else it is a hole until it arrives (or an ancestor stands in, below);
//  - a refined node is replaced by its children (those in the selection)
//    only when ALL of them are drawn, each by itself or its stand-ins; until
//    then the node itself is drawn if held.
// So a region is drawn by exactly one node of a root-to-leaf path (never
// twice), and a region once drawn stays drawn while nodes arrive. No GL.
#pragma once

#include <dp/camera.hpp>
#include <dp/lod_select.hpp>
#include <dp/store.hpp>

#include <cstdint>
#include <span>
#include <vector>

namespace dp::net {

struct DrawSet {
  std::vector<std::uint32_t> nodes; // to draw: held, regions disjoint
  std::uint32_t stand_ins = 0;      // drawn nodes not in the cut (ancestors or descendants standing in)
  bool whole = false;               // every region of the cut is drawn (no hole)
  bool final = false;               // exactly the cut is drawn
};

// nodes: a valid hierarchy; selection: select_nodes(nodes, camera, ...);
// held[i]: node i's DPs are held (held.size() == nodes.size()).
DrawSet draw_set(std::span<const ChunkInfo> nodes, const Selection& selection, const std::vector<bool>& held,
                 const Camera& camera);

// The selection's nodes not held that the picture still waits for: every cut
// node not held, and every ancestor not held some of whose cut descendants
// are not held (it would stand in for them). In fetch order.
std::vector<std::uint32_t> nodes_wanted(std::span<const ChunkInfo> nodes, const Selection& selection,
                                        const std::vector<bool>& held);

} // namespace dp::net

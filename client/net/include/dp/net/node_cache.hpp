// The nodes a client holds under a memory budget (dpview --memory-mb). What
// counts: 72 bytes (sizeof(DifferentialPoint)) for every decoded DP of every
// node held; a client that keeps payloads too adds them (payload_bytes).
// A node that arrives gets room by evicting, least recently drawn first,
// held nodes that are neither drawn now nor in the current cut (replaced
// ancestors, nodes of an earlier view); the arriving node's own descendants
// outside the cut go too, even when drawn, as it covers their region. When
// that cannot make room the node is refused and nothing is evicted, so what
// is held never exceeds the budget. No GL, no network.
#pragma once

#include <dp/lod_select.hpp>
#include <dp/net/cut_draw.hpp>
#include <dp/store.hpp>

#include <cstdint>
#include <optional>
#include <span>
#include <vector>

namespace dp::net {

// The selection a client asks for under a memory budget: select_nodes at
// sse_pixels if its cut's DPs (72 bytes each) fit cut_budget_bytes, else at
// the smallest larger threshold whose cut fits (found by bisection; the cut
// shrinks as the threshold grows), so the server, running select_nodes at
// the threshold the View carries, selects the same nodes. The threshold is a
// float, as the View carries it. cut_budget_bytes 0: no limit. When even the
// roots do not fit, the roots (the coarsest cut) are selected.
struct MemorySelection {
  Selection selection;
  float sse_pixels = 1.0f; // the threshold used: what the View sends
  bool fits = true;        // false: the coarsest cut is over the budget
};
MemorySelection select_within(std::span<const ChunkInfo> nodes, const Camera& camera, double viewport_height,
                              float sse_pixels, std::uint64_t cut_budget_bytes);

class NodeCache {
public:
  // budget_bytes 0: no limit. keep_payloads: payloads count too.
  NodeCache(std::span<const ChunkInfo> nodes, std::uint64_t budget_bytes, bool keep_payloads = false);

  std::uint64_t node_bytes(std::uint32_t node) const;
  const std::vector<bool>& held() const { return held_; }
  std::uint64_t bytes_held() const { return bytes_; }
  std::uint64_t max_bytes_held() const { return max_bytes_; }
  std::uint64_t budget() const { return budget_; }
  std::uint64_t evictions() const { return evictions_; }

  // Room for `arriving` (not held) under the budget: the nodes evicted to
  // make it (now not held), or nothing when it cannot fit (nothing evicted).
  // Then hold() it.
  std::optional<std::vector<std::uint32_t>> make_room(std::uint32_t arriving, const Selection& selection,
                                                      const DrawSet& drawn);
  void hold(std::uint32_t node);
  void evict(std::uint32_t node);
  // The frame's draw set: its nodes count as drawn at `frame` (for the LRU order).
  void mark_drawn(const DrawSet& drawn, std::uint64_t frame);

private:
  bool below(std::uint32_t node, std::uint32_t ancestor) const;
  std::span<const ChunkInfo> nodes_;
  std::uint64_t budget_;
  bool keep_payloads_;
  std::vector<bool> held_;
  std::vector<std::uint64_t> last_drawn_;
  std::uint64_t bytes_ = 0, max_bytes_ = 0, evictions_ = 0;
};

} // namespace dp::net

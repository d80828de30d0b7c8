// The second pass of simplification: the fix-up along tile borders. A tile
// pass keeps, on each side of a tile border, the DPs its own side needs; the
// fix-up lets the DPs near a border go where the other side's (or their own
// side's) surviving DPs cover their surface. Internal to dp_simplify.
//
// Candidates are the DPs the tile pass kept within twice the largest
// coverage radius R of a kept DP of another tile. They are handled a tile at
// a time, so the memory is one tile's border band: the witnesses of every
// sampled cell within R (plus two cell sizes) of the tile's candidates,
// placed exactly as the tile pass placed them. Who owns which witness is not
// carried over from the tile pass but rebuilt: a witness some surviving
// non-candidate covers can never be uncovered by removing candidates, so it
// is dropped; every other one goes to a candidate that covers it (the tile
// pass left every witness covered), and a witness no DP covers pins the
// candidates within R. Then the same greedy as the tile pass: candidates in
// order of redundancy, each pruned only if every witness it owns is covered
// by another surviving DP, which takes it over. So no witness is ever left
// uncovered, whatever the tiles.
#pragma once

#include "tile_pass.hpp"

#include <cstdint>
#include <vector>

namespace dp::detail {

struct FixupOutcome {
  std::vector<std::uint32_t> pruned; // global DP ids, in pruning order
  std::uint64_t candidates = 0;      // DPs the fix-up considered
};

// alive: one flag per sampled DP (1: kept by the tile pass), updated in place.
// cell_radius: per tile, the farthest a witness lies from its cell's DP
// (TileOutcome::cell_radius), which bounds the cells whose witnesses a
// candidate may cover.
Result<FixupOutcome> fix_tile_borders(const TileContext& ctx, const std::vector<Tile>& tiles,
                                      const std::vector<float>& cell_radius, std::vector<std::uint8_t>& alive);

} // namespace dp::detail

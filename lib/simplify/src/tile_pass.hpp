// The first pass of simplification: the greedy pruning of simplify.hpp on
// one tile (rectangular blocks of cells of one or more patches) with its own
// witnesses only. Tiles share no DP and no witness, so they run on all
// threads, and a tile's memory (its DPs, witnesses, neighbour lists) is all
// the pass holds at once per thread. Internal to dp_simplify.
#pragma once

#include <dp/coverage.hpp>
#include <dp/error.hpp>
#include <dp/patch.hpp>
#include <dp/sampling.hpp>
#include <dp/simplify.hpp>

#include <cstdint>
#include <vector>

namespace dp::detail {

// Cells [i0, i0 + rows) x [j0, j0 + cols) of one patch's sampling grid.
struct TileBlock {
  std::uint32_t patch = 0;
  std::uint32_t i0 = 0, j0 = 0, rows = 0, cols = 0;
};

// Whole patches grouped in file order up to `tile_dps` DPs, or, for a patch
// over that, one of k x k blocks of it of at most tile_dps / 4 DPs each;
// every cell is in exactly one tile.
struct Tile {
  std::vector<TileBlock> blocks;
};

struct TileContext {
  const Model& model;         // relative to the DPs' origin
  const SampledModel& sampled;
  const SimplifyParams& params;
  CoverageTolerance tol;
  double k0 = 0.0;            // curvature below this is flat at the scale of the rectangles
};

struct TileOutcome {
  std::vector<std::uint32_t> kept;   // global DP ids, ascending within each block
  std::vector<std::uint32_t> pruned; // global DP ids, in pruning order
  std::uint64_t uncovered = 0;       // witnesses no DP of the tile covers even before pruning
  float cell_radius = 0.0f;          // the farthest any witness lies from its cell's DP
};

std::vector<Tile> plan_tiles(const SampledModel& sampled, std::size_t tile_dps);

// The global id of every DP of the tile, blocks in order, each u-major.
std::vector<std::uint32_t> tile_dp_ids(const SampledModel& sampled, const Tile& tile);

Result<TileOutcome> simplify_tile(const TileContext& ctx, const Tile& tile);

} // namespace dp::detail

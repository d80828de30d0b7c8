// Simplification (Kalaiah & Varshney 2001, section 5; docs/dp-method.md section 8):
// remove the DPs whose surface the remaining rectangles still cover.
//
// Each DP starts out owning the witnesses of its sampling cell: the true
// surface sampled witness_density x witness_density times per cell (the same
// points a holes check at witness_density x the build grid uses). DPs are
// popped from a max-heap on a redundancy factor (how closely a DP resembles
// its neighbours in curvature values, principal directions and normal); a
// popped DP is pruned only if every witness it owns is covered (coverage.hpp)
// by a surviving neighbour, which then owns it; otherwise it is kept for good.
// Neighbours start as the 8-neighbourhood in the patch grid plus the nearest
// DPs of adjacent patches along patch borders, and a pruned DP's neighbours
// inherit its neighbour list. So no witness is ever left uncovered.
#pragma once

#include <dp/coverage.hpp>
#include <dp/error.hpp>
#include <dp/patch.hpp>
#include <dp/sampling.hpp>

#include <cstddef>
#include <cstdint>
#include <vector>

namespace dp {

struct SimplifyParams {
  int witness_density = 4;     // witnesses per sampling cell along u and along v
  bool across_patches = true;  // may a DP of one patch cover another patch's surface
  int max_neighbours = 16;     // cap on a DP's (inherited) neighbour list, nearest kept
  // Coverage kept in reserve for the codec that stores the result (see
  // CoverageTolerance): the defaults absorb dpq's bounds (position 1e-5 of the
  // diagonal, frame 0.25 degree, curvature 1%), so a dpq store has no holes either.
  double reserve_relative = 0.02;
  double reserve_diagonal_fraction = 2e-5;
  // Largest tile, in sampled DPs: the pruning runs tile by tile (whole patches
  // in file order up to this many DPs; a patch larger than this in blocks of
  // at most a quarter of it) on all threads, then a fix-up along the tile
  // borders (docs/simplification.md). Memory is a tile's witnesses and
  // neighbour lists per thread, about 0.9 KB a DP of the tile at the default
  // density. A model within one tile (the teapot up to grid 90) is pruned in
  // one pass, exactly as without tiles.
  std::size_t tile_dps = std::size_t(1) << 18;
};

struct SimplifyResult {
  std::vector<std::uint32_t> kept;        // indices into the sampled DPs, ascending
  std::vector<std::uint32_t> prune_order; // indices of the pruned DPs, in pruning order
  std::uint64_t witnesses = 0;
  std::uint64_t uncovered_witnesses = 0;  // not covered even before pruning (holes of the sampling itself)
  std::size_t tiles = 0;                  // tiles of the first pass
  std::uint64_t border_candidates = 0;    // DPs the border fix-up reconsidered
};

// `sampled` must come from sample_model(model, ...) (its grid, orientation,
// patch ranges and origin are used to place the witnesses, in the DPs' frame).
// progress: per patch while witnesses are placed (the first half), then per
// 1/1000th of the DPs taken from the pruning heap.
Result<SimplifyResult> simplify(const Model& model, const SampledModel& sampled, const SimplifyParams& params,
                                const ProgressFn& progress = {});

// The sampled model restricted to `kept` (ascending indices), patch ranges rebuilt.
SampledModel select_dps(const SampledModel& sampled, const std::vector<std::uint32_t>& kept);

} // namespace dp

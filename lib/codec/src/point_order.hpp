// Orders in which an encoder may visit the DPs of a chunk (encoder side only:
// decoders never need an order, they return DPs in the coded order).
#pragma once

#include <dp/differential_point.hpp>

#include <cstdint>
#include <span>
#include <vector>

namespace dp::detail {

enum class PointOrder {
  input,  // as given (for sampled patches: the sampling grid, row after row)
  morton, // Z-order of the positions quantized to 2^21 cells per axis over the chunk's bounds
  chain,  // greedy nearest-neighbour chain from the first DP; when no unvisited DP is
          // within a few grid cells it jumps to the next unvisited DP in Morton order
};

// A permutation of [0, dps.size()).
std::vector<std::uint32_t> point_order(std::span<const DifferentialPoint> dps, PointOrder order);

} // namespace dp::detail

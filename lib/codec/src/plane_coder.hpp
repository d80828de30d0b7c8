// The entropy stage of dpq's fast profile (payload format 4): streams of
// signed residuals as byte planes, compressed with zstd (its Huffman literals
// and repeat matches do the work of the range coder's adaptive bit models at
// a few nanoseconds a value instead of a few decisions of 5 ns each).
//
// Each residual v is zigzag-mapped (0, -1, 1, -2, ... to 0, 1, 2, 3, ...);
// a value below 255 is its own byte in the stream's plane, a larger one is
// the byte 255 and its excess (z - 255) as a LEB128 varint in the group's
// escape area. Streams are compressed in groups (one zstd frame each, so that
// streams with unlike statistics get their own Huffman tables):
//   per group: u32 frame_bytes, then a zstd frame without its 4-byte magic
//   number (frame_bytes long) of the group's planes (count bytes per stream,
//   in stream order) followed by its escapes. A frame must hold its content
//   size, at most 6 bytes a value (so a reader allocates no more than the
//   DP count allows), and be exactly frame_bytes long.
#pragma once

#include <dp/error.hpp>

#include <cstdint>
#include <span>
#include <vector>

namespace dp::detail {

// The largest residual magnitude the planes carry (the dpq limit, 2^30 - 1).
inline constexpr std::int32_t k_plane_max_residual = (1 << 30) - 1;

// Appends the groups to out. Every stream holds the same number of values,
// each |v| <= k_plane_max_residual; groups[g] lists the streams of group g
// (indices into streams), every stream in exactly one group.
void encode_planes(std::span<const std::span<const std::int32_t>> streams,
                   std::span<const std::vector<int>> groups, int zstd_level, std::vector<std::uint8_t>& out);

// Decodes `count` values per stream into streams[k] (resized) from the front
// of body, with the same groups; `consumed` receives the bytes the groups
// used. Bad frames, sizes, escapes or values give truncated / corrupt /
// out_of_range, never a partial result reported as success.
Status decode_planes(std::span<const std::uint8_t> body, std::size_t count, std::span<const std::vector<int>> groups,
                     std::span<std::vector<std::int32_t>* const> streams, std::size_t& consumed);

} // namespace dp::detail

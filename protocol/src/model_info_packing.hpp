// PackedModelInfo's compression (messages.hpp): a ModelInfo payload's chunk
// entries stored field byte by field byte, then zstd.
#pragma once

#include <dp/error.hpp>

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

namespace dp::protocol::detail {

// Bytes of one chunk entry in a ModelInfo payload (every ChunkInfo field but
// the file's flags and payload offset).
inline constexpr std::size_t k_chunk_entry_wire_bytes = 4 + 4 + 4 + 6 * 4 + 4 * 4 + 8 + 8 + 2 + 2 + 4 + 4 + 4 + 8 + 8;

// The packed payload of `raw`, a ModelInfo payload ending in its `chunks`
// entries (raw.size() >= chunks x k_chunk_entry_wire_bytes).
std::vector<std::uint8_t> pack_model_info(std::span<const std::uint8_t> raw, std::uint32_t chunks);

// The ModelInfo payload back from a packed one, not yet checked as a
// ModelInfo. Errors: truncated (shorter than its 8-byte prefix), too_large
// (raw_bytes over 1024 x the packed bytes + 64 KiB, or chunks over the
// store's limit), corrupt (a zstd frame that does not decode to exactly
// raw_bytes, or raw_bytes too short for its entries).
Result<std::vector<std::uint8_t>> unpack_model_info(std::span<const std::uint8_t> packed);

} // namespace dp::protocol::detail

// Which nodes one HTTP range request carries: the next node the client wants
// most, with the neighbours in the file it also wants, so one request brings
// several small payloads. Table order is file order (store.hpp), so table
// neighbours' payloads are adjacent bytes.
#pragma once

#include <dp/store.hpp>

#include <cstdint>
#include <optional>
#include <span>

namespace dp::net {

// Table entries [first, end): their payloads are the file's bytes [offset, offset + bytes).
struct ChunkRange {
  std::uint32_t first = 0, end = 0;
  std::uint64_t offset = 0, bytes = 0;
};

// From order[cursor] on, the first chunk with wanted[c] != 0 (cursor is left
// just past it), extended forwards, then backwards, over table neighbours
// that are wanted too while the range stays within max_bytes (the first
// chunk is taken whole whatever its size). nullopt when no wanted chunk is
// left in order. chunks: a parsed table (contiguous payloads); wanted has one
// flag per chunk; order holds table indices < chunks.size().
std::optional<ChunkRange> next_range(std::span<const ChunkInfo> chunks, std::span<const std::uint32_t> order,
                                     std::span<const std::uint8_t> wanted, std::size_t& cursor,
                                     std::uint64_t max_bytes);

} // namespace dp::net

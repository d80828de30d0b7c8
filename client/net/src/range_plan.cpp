#include <dp/net/range_plan.hpp>

namespace dp::net {

std::optional<ChunkRange> next_range(std::span<const ChunkInfo> chunks, std::span<const std::uint32_t> order,
                                     std::span<const std::uint8_t> wanted, std::size_t& cursor,
                                     std::uint64_t max_bytes) {
  while (cursor < order.size() && !wanted[order[cursor]]) ++cursor;
  if (cursor == order.size()) return std::nullopt;
  const std::uint32_t c = order[cursor++];
  ChunkRange r{c, c + 1, chunks[c].payload_offset, chunks[c].payload_bytes};
  while (r.end < chunks.size() && wanted[r.end] && r.bytes + chunks[r.end].payload_bytes <= max_bytes)
    r.bytes += chunks[r.end++].payload_bytes;
  while (r.first > 0 && wanted[r.first - 1] && r.bytes + chunks[r.first - 1].payload_bytes <= max_bytes) {
    --r.first;
    r.bytes += chunks[r.first].payload_bytes;
    r.offset = chunks[r.first].payload_offset;
  }
  return r;
}

} // namespace dp::net

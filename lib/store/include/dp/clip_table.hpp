// The edge-clip side table (store format 1.4): each chunk payload ends with
// the clip codes (differential_point.hpp, clip_code) of its clipped DPs,
// after the codec's bytes, so every codec (raw, dpq, Draco, meshopt) carries
// them the same way and decodes them exactly (they are not quantized again),
// and only DPs near an edge pay for them.
//
// Layout, little-endian, at the end of the payload:
//   version   u8, 1
//   count     LEB128 varint, clipped DPs (<= the chunk's DP count)
//   entries   count x (index gap: LEB128 varint, index - previous index - 1,
//             the first from -1; clip[0] u8; clip[1] u8, not both zero)
//   length    u32, the bytes of the whole table, this field included
// Indices are in decoded order (the order the chunk's codec decodes to) and
// strictly increasing. A chunk without clipped DPs carries 6 bytes.
#pragma once

#include <dp/differential_point.hpp>
#include <dp/error.hpp>

#include <cstdint>
#include <span>
#include <vector>

namespace dp {

inline constexpr std::uint8_t k_clip_table_version = 1;
inline constexpr std::uint64_t k_clip_table_min_bytes = 6;
inline constexpr std::uint64_t k_clip_table_entry_max_bytes = 7;
// The first store minor whose payloads end with a clip table.
inline constexpr std::uint16_t k_clip_table_store_minor = 4;

struct ClipEntry {
  std::uint32_t index = 0;
  std::uint8_t clip[2] = {0, 0};
};

// Appends the table of the clipped DPs among dps (indices into dps) to out.
void append_clip_table(std::span<const DifferentialPoint> dps, std::vector<std::uint8_t>& out);

// Appends a table of the given entries (indices strictly increasing, below
// 2^32, each with a non-zero clip) to out.
void append_clip_table(std::span<const ClipEntry> entries, std::vector<std::uint8_t>& out);

// Reads the table at the end of payload for a chunk of dp_count DPs into
// entries and returns the length of what precedes it (the codec's bytes).
// Every field is validated (version, length within the payload, count and
// every index below dp_count, increasing, clip nibbles <= k_clip_steps and
// not all zero, the table consumed exactly); a damaged table is a named
// `corrupt` or `truncated` error, and nothing is allocated beyond what the
// payload's length justifies.
Result<std::size_t> read_clip_table(std::span<const std::uint8_t> payload, std::uint64_t dp_count,
                                    std::vector<ClipEntry>& entries);

// Sets the clip codes of out from entries (indices checked by read_clip_table
// to be below out.size()); every other DP is left unclipped.
void apply_clip_table(std::span<const ClipEntry> entries, std::span<DifferentialPoint> out);

} // namespace dp

// The store's optional note: a short UTF-8 text (the tools write one JSON
// object) saying how the DPs were made, e.g. the curvature estimator's
// settings for a mesh or cloud. It follows the last payload, so the 256-byte
// header and the chunk table keep their layout:
//
//   bytes 0..7    magic "DPSNOTE\0"
//   bytes 8..11   note section version (uint32, 1)
//   bytes 12..15  text length L (uint32, 1 .. k_store_note_max_bytes)
//   bytes 16..    L bytes of text
//   then          XXH3-64 (checksum64) of the 16 + L bytes before it
//
// The section is versioned by its own field, not by the store's minor
// version; readers built before it refuse a file that has one (the bytes
// after the last payload), readers since read both.
#pragma once

#include <dp/error.hpp>

#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace dp {

inline constexpr std::uint32_t k_store_note_version = 1;
inline constexpr std::size_t k_store_note_max_bytes = 16384;
inline constexpr std::size_t k_store_note_overhead = 24; // magic, version, length, checksum

// The section for `text` (1 .. k_store_note_max_bytes bytes); invalid_argument otherwise.
Result<std::vector<std::uint8_t>> encode_store_note(std::string_view text);

// The text of a section that fills `bytes` exactly; errors (corrupt for
// bytes that are no note section, unsupported_version, out_of_range,
// truncated, checksum_mismatch) name the source and what is wrong.
Result<std::string> decode_store_note(std::span<const std::uint8_t> bytes, const std::string& source);

} // namespace dp

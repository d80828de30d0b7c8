// The `raw` chunk codec: the paper's 62-byte DP, the reference every other
// codec is measured against. Per DP, little-endian: diffuse RGB, specular RGB
// (6 x uint8), position, dir_u, dir_v, normal (12 x float32), k_u, k_v
// (2 x float32). Half-widths are not stored: the decoder recomputes them with
// half_width() from the store's epsilon and delta, bit-identically.
#pragma once

#include <dp/differential_point.hpp>
#include <dp/error.hpp>

#include <cstdint>
#include <span>
#include <vector>

namespace dp {

// Appends dps.size() * 62 bytes to out.
void encode_raw(std::span<const DifferentialPoint> dps, std::vector<std::uint8_t>& out);

// Decodes exactly out.size() DPs from payload, which must hold exactly
// out.size() * 62 bytes (truncated / out_of_range otherwise). Values are taken
// as stored: callers that need finiteness check is_finite().
Status decode_raw(std::span<const std::uint8_t> payload, double epsilon, double delta,
                  std::span<DifferentialPoint> out);

} // namespace dp

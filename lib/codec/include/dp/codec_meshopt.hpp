// Baseline codec `meshopt`: meshoptimizer's vertex codec with its filters,
// then zstd, for comparison with dpq at equal error. Four vertex streams in
// the chunk's order: positions (int32 x 3, quantized over the chunk with the
// step that meets the position bound), the frame as a quaternion
// (meshopt_encodeFilterQuat), the curvatures (meshopt_encodeFilterExp, one
// exponent per value), colours (6 bytes + 2 zero). Filter bits are raised
// until a trial decode meets the bounds.
//
// Payload, little-endian: u8 format = 1, u8 quaternion bits, u8 mantissa
// bits, u8 zero, u32 dp_count, f32 origin[3], f64 position step, then one zstd frame whose
// content is, per stream, u32 length + meshopt_encodeVertexBuffer output.
// The decoder refuses a frame that claims more than the four streams' bound
// for the chunk's DP count before allocating.
#pragma once

#include <dp/codec_draco.hpp>
#include <dp/differential_point.hpp>
#include <dp/error.hpp>

#include <cstdint>
#include <span>
#include <vector>

namespace dp {

Status encode_meshopt(std::span<const DifferentialPoint> dps, const BaselineBounds& bounds,
                      std::vector<std::uint8_t>& out);
Status decode_meshopt(std::span<const std::uint8_t> payload, double epsilon, double delta,
                      std::span<DifferentialPoint> out);

} // namespace dp

// The `dpq` chunk codec: DPs quantized to per-store error bounds, each DP
// predicted from the previously decoded one, residuals coded with an
// adaptive binary range coder.
//
// It sees DPs only (never the surface they came from) and treats a chunk as a
// set: the encoder may reorder the DPs (sampling order, with or without its
// rows, Morton order or a nearest-neighbour chain, whichever a size estimate
// says codes smallest) and the decoder returns them in the coded order.
//
// Prediction, per DP p from its predecessor a, the previously decoded DP
// (and the one before, b). When the chunk is a grid in sampling order the
// encoder writes its row stride; then a row start's predecessor is the DP
// above it (b the one above that), and the other DPs also see the row above
// (u, ul, ur: up, up-left, up-right):
//  - position, in a's frame (u, v, n): the tangent step is, per chunk, b->a's
//    step carried over by the rotation n_b -> n_a, the central difference of
//    the row above (ur - ul) / 2, or a least-noise linear predictor over 8
//    grid neighbours; the height above a's tangent plane is a's osculating
//    paraboloid (k_u x^2 + k_v y^2) / 2 at the decoded step.
//    The residual is quantized per local axis with step position_step.
//  - frame: a's frame tilted by a's shape operator along the decoded step and
//    turned by 0-3 quarter turns about the normal (principal directions swap
//    or flip sign between neighbours; the turn count is coded); the residual
//    rotation is a unit quaternion coded "smallest three" (index of the
//    largest component, the other three quantized with step frame_step, or
//    frame_step / 4 for the rare DP whose coarse code misses the bound: a
//    per-DP flag).
//    Decoded frames are re-orthonormalised by one Newton step (no square
//    root), the tilt is written out for an orthonormal frame (one square root
//    and one division per DP); format 2 normalised exactly (read).
//  - curvatures: a signed code, linear below curvature_floor (step
//    floor / 64) and logarithmic above it (ratio 65/64), predicted by a's
//    code or, per chunk, by the same 8-neighbour predictor on the codes.
//  - colours: an index into a per-chunk palette of (diffuse, specular) pairs.
// Half-widths are not stored: the decoder recomputes them with half_width().
// Encoder and decoder run the same prediction code on the same decoded
// floats with IEEE +,-,*,/,sqrt only (built with -ffp-contract=off), so their
// predictions are bit-identical and quantization errors never accumulate.
//
// Error bounds (maximum over all DPs; dpq_max_* below):
//  - position: sqrt(3)/2 * position_step (plus float rounding of the result)
//  - frame: angle of the rotation between coded and true frame, the encoder
//    checks every DP against sqrt(3) * frame_step
//  - curvature: |k' - k| <= max(|k|, curvature_floor) / 128
//  - colours: exact
//
// Payload, little-endian (format 3, written; format 2 has the same layout and
// rounds its predicted frames with normalisations and minimal rotations of a
// square root or division each: read, the decoder rounds as the payload's
// format says; format 1 had no predictor and stride and used one context
// model per stream: refused as unsupported_version):
//   u8 format = 3 (or 2), u8 order (informational), u8 entropy = 0, u8 predictor
//   (step and curvature predictor bits, 0 without a stride)
//   u32 dp_count, u32 row stride (0: none, else 2 <= stride < dp_count)
//   f32 position[3], normal[3], dir_u[3] of the first DP (exact)
//   u16 palette_count (1..dp_count, 0 only when dp_count = 0), 6 bytes each
//   the range-coded residual streams, to the end of the payload; a residual's
//   context is the size of its predecessor's (and with a stride, of the one
//   above it) in the same stream
//
// Payload format 4, the fast profile (codec dpq-fast: DpqProfile::fast): the
// same header with format = 4 and entropy = 1, the same candidate choice,
// quantization and prediction as format 3 (a chunk decodes to the very DPs
// of its format 3 payload, so the error bounds are the same), and instead of
// the range coder the residual streams as byte planes in zstd frames
// (plane_coder.hpp in lib/codec/src): one frame of the eleven geometry
// streams, then, with a palette of two or more colours, one of the colour
// indices; then zero bytes up to the size that keeps the payload at most
// k_dpq_max_dps_per_byte DPs a byte (store.hpp), exactly as many as that needs.
#pragma once

#include <dp/differential_point.hpp>
#include <dp/dpq_params.hpp>
#include <dp/error.hpp>

#include <cstdint>
#include <span>
#include <vector>

namespace dp {

// The payload format written (3) and the older one still read (2).
inline constexpr std::uint8_t k_dpq_format = 3;
inline constexpr std::uint8_t k_dpq_format_exact = 2;
// The fast profile's format: format 3's quantization and prediction, its
// residual streams in zstd-compressed byte planes (entropy = 1) instead of
// the range coder (entropy = 0).
inline constexpr std::uint8_t k_dpq_format_fast = 4;
inline constexpr std::uint8_t k_entropy_range = 0;
inline constexpr std::uint8_t k_entropy_planes = 1;

// compact: payload format 3 (the default, smallest); fast: format 4.
enum class DpqProfile : std::uint8_t { compact = 0, fast = 1 };


enum class DpqOrder : std::uint8_t { input = 0, morton = 1, chain = 2, best = 255 };

struct DpqEncodeOptions {
  // best: sampling order with its rows for a chunk that is a grid in sampling
  // order, else the smallest of sampling, Morton and chain order.
  DpqOrder order = DpqOrder::best;
  // false: the candidate (order, rows, predictor) is chosen from a size
  // estimate over at most 2048 of its DPs, and only it is encoded; true: every
  // candidate is encoded and the smallest kept (several times slower, a few
  // per cent smaller: the reference that measures the estimate).
  bool exhaustive = false;
  DpqProfile profile = DpqProfile::compact;
};

// Appends one payload to out. Fails on invalid parameters, non-finite DPs, a
// palette of more than 65535 colours, or residuals beyond 2^30 steps (a
// chunk larger than 10^4 bounding diagonals).
Status encode_dpq(std::span<const DifferentialPoint> dps, const DpqParams& params,
                  const DpqEncodeOptions& options, std::vector<std::uint8_t>& out);

// Decodes exactly out.size() DPs. Every count, length, code range and decoded
// value is checked; bad input gives truncated / corrupt / out_of_range /
// unsupported_version, never partial garbage reported as success.
Status decode_dpq(std::span<const std::uint8_t> payload, const DpqParams& params, double epsilon, double delta,
                  std::span<DifferentialPoint> out);

} // namespace dp

// Baseline codec `draco`: each chunk a Draco point cloud (kd-tree encoder,
// speed 0), for comparison with dpq at equal error. Attributes: POSITION
// (float3), NORMAL (float3, octahedral), dir_u (GENERIC float3), the two
// curvatures (GENERIC float2, as the same signed-log code dpq uses, so the
// error is relative), colours (GENERIC uint8 x 6, lossless).
// The kd-tree encoder reorders points; dir_v is rebuilt as normal x dir_u
// after re-orthonormalising. Quantization bits are chosen per chunk from the
// bounds, then raised until a trial decode meets them.
//
// Payload: u8 format = 1, f64 curvature floor, then the Draco buffer.
#pragma once

#include <dp/differential_point.hpp>
#include <dp/error.hpp>
#include <dp/store.hpp>

#include <cstdint>
#include <span>
#include <vector>

namespace dp {

// Error bounds a baseline codec is built to (model units and degrees).
struct BaselineBounds {
  double max_position_error = 0;   // model units, > 0
  double max_frame_degrees = 0.25;
  double max_curvature_relative = 0.01;
  double curvature_floor = 0;      // 1 / model units, > 0 (as DpqParams)
};

// The bounds matching the default dpq error bounds for this header's model.
BaselineBounds baseline_bounds_for(const StoreHeader& header);

Status encode_draco(std::span<const DifferentialPoint> dps, const BaselineBounds& bounds,
                    std::vector<std::uint8_t>& out);
Status decode_draco(std::span<const std::uint8_t> payload, double epsilon, double delta,
                    std::span<DifferentialPoint> out);

} // namespace dp

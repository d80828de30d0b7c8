// The dpq codec's quantization parameters: part of a store's header and of
// the wire's ModelInfo, so they live with the format, below the codec
// (codec_dpq.hpp), which a reader of the header alone does not need.
#pragma once

#include <dp/error.hpp>

namespace dp {

// Quantization parameters of a store (kept in its header).
struct DpqParams {
  double position_step = 0.0;   // model units, > 0
  double frame_step = 0.0;      // quaternion component step, in (0, 0.05]
  double curvature_floor = 0.0; // 1 / model units, > 0
  friend bool operator==(const DpqParams&, const DpqParams&) = default;
};

// Error bounds a store is built to.
struct DpqErrorBounds {
  double position_fraction = 1e-5; // of the model's bounding diagonal
  double frame_degrees = 0.25;
  // Curvatures below curvature_floor_fraction / diagonal are coded with an
  // absolute error (floor / 128): a radius of curvature 1000x the model size.
  double curvature_floor_fraction = 1e-3;
};

// Parameters meeting `bounds` for a model of the given bounding diagonal (> 0).
DpqParams dpq_params_for(double bounding_diagonal, const DpqErrorBounds& bounds = {});
// out_of_range unless position_step is in (0, k_dpq_max_position_step],
// frame_step in (0, 0.05] and curvature_floor in (1e-30, k_dpq_max_curvature_floor]
// (NaN and Inf refused): beyond those, decoded positions or curvatures would
// overflow float.
inline constexpr double k_dpq_max_position_step = 1e20;
inline constexpr double k_dpq_max_curvature_floor = 1e20;
Status validate_dpq_params(const DpqParams& params);

double dpq_max_position_error(const DpqParams& params);   // model units
double dpq_max_frame_error_degrees(const DpqParams& params);
inline constexpr double k_dpq_max_curvature_relative_error = 1.0 / 128.0;

} // namespace dp

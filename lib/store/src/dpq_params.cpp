// The dpq parameters a store header or a ModelInfo carries: derived from error
// bounds and validated here, so the store and the wire decoder need no codec.
#include <dp/dpq_params.hpp>

#include <cmath>
#include <string>

namespace dp {
namespace {
constexpr double k_sqrt3 = 1.7320508075688772;
constexpr double k_pi = 3.14159265358979323846;
} // namespace

DpqParams dpq_params_for(double diagonal, const DpqErrorBounds& bounds) {
  DpqParams p;
  // 1% margins absorb float rounding of the decoded values.
  p.position_step = 0.99 * bounds.position_fraction * diagonal * 2.0 / k_sqrt3;
  p.frame_step = 0.99 * bounds.frame_degrees * k_pi / 180.0 / k_sqrt3;
  p.curvature_floor = bounds.curvature_floor_fraction / diagonal;
  return p;
}

double dpq_max_position_error(const DpqParams& p) { return p.position_step * k_sqrt3 * 0.5; }
double dpq_max_frame_error_degrees(const DpqParams& p) { return p.frame_step * k_sqrt3 * 180.0 / k_pi; }


// Limits keep every decoded value a finite float: a position residual of up
// to 2^30 steps, and any curvature floor, stay far below FLT_MAX (3.4e38).
Status validate_dpq_params(const DpqParams& p) {
  if (!(p.position_step > 0.0 && p.position_step <= k_dpq_max_position_step))
    return make_error(ErrorCode::out_of_range, "dpq position step " + std::to_string(p.position_step) +
                                                   " (at most " + std::to_string(k_dpq_max_position_step) + ")");
  if (!(p.frame_step > 0.0 && p.frame_step <= 0.05))
    return make_error(ErrorCode::out_of_range, "dpq frame step " + std::to_string(p.frame_step));
  if (!(p.curvature_floor > 1e-30 && p.curvature_floor <= k_dpq_max_curvature_floor))
    return make_error(ErrorCode::out_of_range, "dpq curvature floor " + std::to_string(p.curvature_floor));
  return {};
}

} // namespace dp

// Errors between two sets of the same DPs (a reference and a lossy copy), for
// checking a codec's error bounds. DPs are matched by position (nearest DP of
// the reference), so codecs that reorder a chunk compare correctly.
#pragma once

#include <dp/differential_point.hpp>

#include <cstdint>
#include <span>

namespace dp {

// The angle (radians) of the rotation taking a's frame (dir_u, dir_v, normal)
// to b's: 0 for identical frames; at least the angle between any pair of
// corresponding axes.
double frame_angle_radians(const DifferentialPoint& a, const DifferentialPoint& b);

struct CompareStats {
  std::uint64_t reference_dps = 0, other_dps = 0;
  // Reference DPs no DP of the other set is nearest to (a match is 1:1 when 0
  // and the counts agree).
  std::uint64_t unmatched = 0;
  double max_position_error = 0, sum_position_error = 0; // model units
  double max_frame_degrees = 0;
  // |k' - k| / max(|k|, curvature_floor), over k_u and k_v.
  double max_curvature_relative = 0;
  std::uint64_t colour_mismatches = 0;
  double mean_position_error() const { return other_dps ? sum_position_error / double(other_dps) : 0.0; }
};

// Matches every DP of `other` to its nearest DP (by position) in `reference`
// and accumulates the errors into stats. curvature_floor > 0, 1 / model units.
void compare_dps(std::span<const DifferentialPoint> reference, std::span<const DifferentialPoint> other,
                 double curvature_floor, CompareStats& stats);

} // namespace dp

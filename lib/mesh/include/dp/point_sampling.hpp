// Differential points at the points of a mesh or cloud, from a curvature
// estimate: one DP per input point, no resampling, grouped into spatially
// coherent chunks for the store.
#pragma once

#include <dp/curvature_estimate.hpp>
#include <dp/sampling.hpp>

namespace dp {

// Most DPs one chunk of a point set holds.
inline constexpr std::uint32_t k_point_chunk_dps = 4096;

// Default largest half-width of a point set's DPs, in sample spacings: below
// the patches' 3 (k_default_delta_spacings), since a scan's fine detail and
// thin parts (a bunny's ears) make wide rectangles overhang; measured on
// bunny00 in scripts/mesh-table (2 spacings: 3.7x fewer DPs, 29-31 dB; 3: 9x,
// 23-26 dB).
inline constexpr double k_point_delta_spacings = 2.1;

struct PointSamplingParams {
  double epsilon = 0.1; // max principal error, (0, 1]
  double delta = 0.0;   // max half-width, model units; <= 0: k_point_delta_spacings * the estimate's spacing
  Rgb8 diffuse{200, 180, 150};
  Rgb8 specular{255, 255, 255};
};

// The world point a set's DPs are measured from: the centre of the points'
// bounds rounded to a multiple of the power of two at or above their
// diagonal, as model_origin does for patches. set must not be empty.
glm::dvec3 point_set_origin(const PointSet& set);

// The DP of one frame: position relative to origin, half-widths from
// epsilon and delta (half_width), params' colours.
DifferentialPoint point_dp(const SurfaceFrame& f, const glm::dvec3& origin, double epsilon, double delta,
                           const PointSamplingParams& params);

// The DPs of set (positions relative to point_set_origin(set)), ordered by cell of a grid over
// the bounds and cut into chunks of at most k_point_chunk_dps
// (patch_first gives the chunks). grid is 0 and flipped false. Fails when
// epsilon is outside (0, 1], delta is not finite, est does not match set, or
// a DP would not be finite.
Result<SampledModel> sample_point_set(const PointSet& set, const CurvatureEstimate& est, const PointSamplingParams& params);

} // namespace dp

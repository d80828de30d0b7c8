// dpbuild for meshes and point clouds (.ply .off .stl .xyz .las): DPs at the
// input's points with estimated curvature, stored unsimplified at the
// finest level, coarser levels above it unless one level is asked for.
#pragma once

#include <dp/codec.hpp>
#include <dp/curvature_estimate.hpp>
#include <dp/hierarchy.hpp>
#include <dp/point_sampling.hpp>

#include <string>

namespace dp::tools {

struct PointBuildArgs {
  std::string input, output;
  Codec codec = Codec::dpq;
  PointSamplingParams sampling;
  EstimatorParams estimator;
  bool json = false, quiet = false;
  // Levels of detail over the DP set (hierarchy.hpp's build_dp_set_hierarchy);
  // levels 1 writes one level of spatial chunks, as before.
  HierarchyParams hierarchy;
};

// Reads, estimates, samples, encodes and writes; prints progress on stderr
// (unless quiet) and one JSON summary on stdout (with json), the estimator's
// settings and figures included. Returns the process exit status (0, or 1
// after printing the error).
int build_point_set_store(const PointBuildArgs& args);

} // namespace dp::tools

// dpbuild for meshes and point clouds (.ply .obj .off .stl .xyz .las): DPs at
// the input's points with estimated curvature, simplified against the input
// (dp/point_simplify.hpp) unless told not to.
#pragma once

#include <dp/codec.hpp>
#include <dp/curvature_estimate.hpp>
#include <dp/hierarchy.hpp>
#include <dp/point_sampling.hpp>
#include <dp/simplify_cover.hpp>

#include <string>

namespace dp::tools {

struct PointBuildArgs {
  std::string input, output;
  Codec codec = Codec::dpq;
  PointSamplingParams sampling;
  EstimatorParams estimator;
  bool simplify = true;
  CoverParams cover;
  // Levels of detail over the simplified DPs (build_dp_set_hierarchy, k-d tree
  // nodes); false writes the single level.
  bool hierarchy = true;
  HierarchyParams hierarchy_params;
  bool check = false; // after writing: decode the store, count the witnesses it leaves uncovered
  bool json = false, quiet = false;
};

// Reads, estimates, samples, simplifies, encodes and writes (the estimator's
// settings in the store's note, store_note.hpp); prints progress on stderr
// (unless quiet) and one JSON summary on stdout (with json), the estimator's
// settings and figures included. Returns the process exit status (0; 1 after
// printing an error; 3 when the check finds NaN/Inf or holes in any level).
int build_point_set_store(const PointBuildArgs& args);

} // namespace dp::tools

// Simplification of a mesh's or cloud's DPs against the input itself: the
// witnesses are the mesh's vertices and edge midpoints with the mesh's own
// (area-weighted, interpolated) normals, or the cloud's points with their
// estimated normals; simplify_by_cover (simplify_cover.hpp) keeps the DPs
// that cover them.
#pragma once

#include <dp/curvature_estimate.hpp>
#include <dp/point_sampling.hpp>
#include <dp/simplify_cover.hpp>

#include <vector>

namespace dp {

// The witnesses of set, in the frame of origin (point_set_origin). A mesh:
// every vertex and every edge's midpoint (the corners of the triangles'
// midpoint subdivision), normals from the winding (a vertex no triangle with
// area touches takes est's normal), margin the largest half circumradius
// (at most half the longest edge) of the halved triangles around it, so the
// margins' balls cover every triangle. A cloud: its points, est's normals,
// margin half est.spacing. est must match set. sources (when not null)
// receives per witness the point whose frame is nearest it (the vertex
// itself, or an edge's first end).
std::vector<CoverWitness> point_set_witnesses(const PointSet& set, const CurvatureEstimate& est, const glm::dvec3& origin,
                                              std::vector<std::uint32_t>* sources = nullptr);

// The bounding-box diagonal of the set's points (0 for one point).
double point_set_diagonal(const PointSet& set);

struct PointSimplifyStats {
  CoverResult cover;
  std::size_t added_dps = 0; // DPs added at witnesses no point's DP covers
};

// sampled (from sample_point_set(set, est, ...)) restricted to the DPs
// simplify_by_cover keeps against point_set_witnesses, in the same spatial
// order, cut again into chunks of at most k_point_chunk_dps. A witness no
// DP covers at all (the midpoint of an edge longer than the rectangles
// reach) first gets a DP of its own: its source point's frame moved onto
// it, so no witness is left a hole. stats (when not null) receives the figures.
Result<SampledModel> simplify_point_samples(const PointSet& set, const CurvatureEstimate& est, const SampledModel& sampled,
                                            const CoverParams& params = {}, PointSimplifyStats* stats = nullptr,
                                            const ProgressFn& progress = {});

} // namespace dp

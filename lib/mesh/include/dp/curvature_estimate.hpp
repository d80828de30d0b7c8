// Normals, principal curvatures and principal directions estimated at every
// point of a mesh or cloud: neighbourhoods from a k-d tree, a weighted
// polynomial (jet) fit in a local frame, the curvature tensor from the fit's
// fundamental forms.
//
// Conventions as dp::SurfaceFrame (geometry.hpp): k > 0 where the surface
// bends toward +normal; |k_u| >= |k_v|; dir_u x dir_v = normal. Normals follow
// the mesh's triangle winding, or the file's normals, or for a cloud without
// normals are oriented by propagation (outward from the topmost point): each
// point's frame is fitted from its PCA normal, then the fitted normals are
// turned to agree over a minimum spanning tree of the 10-nearest graph (where
// the fits read a subsample, the subsample's graph, every other point agreeing
// with its nearest subsample point).
#pragma once

#include <dp/error.hpp>
#include <dp/geometry.hpp>
#include <dp/point_set.hpp>

#include <cstddef>
#include <vector>

namespace dp {

struct EstimatorParams {
  double radius = 0.0;          // neighbourhood radius, model units; <= 0: from radius_spacings
  double radius_spacings = 0.0; // > 0: radius = this many sample spacings (see estimate_spacing);
                                // <= 0: chosen from the data, 3 to 20 spacings, by pilot fits that
                                // measure noise and curvature and balance the fit's bias against its noise
  int degree = 2;               // jet degree: 2 (quadric) or 3 (cubic)
  int passes = 2;               // fits per point at most; each later pass refits in the frame of the last fit's normal, skipped once a fit turns the normal by under 5 degrees
  int threads = 0;              // worker threads; 0: dp::default_thread_count() (DP_THREADS, else every core)
};

struct CurvatureEstimate {
  std::vector<SurfaceFrame> frames; // one per input point, all values finite
  double spacing = 0;               // the data's sample spacing, model units
  double radius = 0;                // the radius used, model units
  double noise = 0;                 // the pilot's noise estimate, model units (0 unless the radius was chosen)
  int degree = 0, passes = 0, threads = 0;
  std::size_t fallbacks = 0;        // points with too few distinct neighbours: flat frame, k = 0
  std::size_t fit_points = 0;       // points the fits read their neighbourhoods from: all of them, or
                                    // where the radius holds more than about 100, a fixed subsample of
                                    // that density (noise averaging stops there; fits cost stays bounded)
  bool propagated_normals = false;  // cloud normals were estimated and oriented by propagation
};

// The sample spacing of a set: the median over points of the distance to the
// 8th nearest other point, times sqrt(pi / 8), so that one point per
// spacing^2 of area gives back the spacing on a uniform sampling (mesh or
// random). 0 for fewer than 2 distinct points.
double estimate_spacing(const std::vector<glm::dvec3>& positions);

// The estimate at every point. Fails only for invalid parameters (degree not
// 2 or 3, passes < 1, a non-finite radius, threads < 0) or an empty set;
// duplicates, flat regions, boundaries and isolated points give finite frames.
// Where fewer neighbours than the fit needs lie within the radius, the
// nearest ones are used instead (so the radius adapts to sparse regions).
Result<CurvatureEstimate> estimate_curvature(const PointSet& set, const EstimatorParams& params = {});

} // namespace dp

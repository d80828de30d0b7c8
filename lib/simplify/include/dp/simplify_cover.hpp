// Simplification of DPs that have no patch grid (meshes and point clouds,
// dp/point_sampling.hpp): keep few DPs whose rectangles still cover every
// witness, a point of the input surface (a mesh's vertices and edge
// midpoints, a cloud's points) with the radius of surface it stands for.
//
// Greedy set cover: the DP covering the most witnesses not yet covered
// (coverage.hpp's covers(), with the witness's margin; for a witness no DP
// covers with its margin, without it) is kept, those
// witnesses become its own, and so on until every witness any DP covers is
// owned; then a kept DP whose every witness others kept still cover is
// dropped (those covering the fewest first). The result is deterministic. Rectangles keep their half-widths (the
// store derives them from epsilon and delta): the DP sizing is the caller's,
// through those two. Witnesses no DP covers even before selection are counted
// (holes of the input sampling, not of the simplification).
#pragma once

#include <dp/coverage.hpp>
#include <dp/differential_point.hpp>
#include <dp/error.hpp>
#include <dp/progress.hpp>

#include <cstdint>
#include <span>
#include <vector>

namespace dp {

// A point of the input surface and the radius (model units, >= 0) of the
// surface piece around it that must be covered with it.
struct CoverWitness {
  SurfaceSample sample;
  float margin = 0.0f;
};

struct CoverParams {
  // Room left for the codec, as SimplifyParams (simplify.hpp): the defaults absorb dpq's bounds.
  double reserve_relative = 0.02;
  double reserve_diagonal_fraction = 2e-5;
};

struct CoverResult {
  std::vector<std::uint32_t> kept; // indices into dps, ascending
  std::uint64_t witnesses = 0;
  std::uint64_t uncovered_witnesses = 0; // covered by no DP even before selection
};

// dps and witnesses in one frame (the DPs' origin); epsilon the store's;
// diagonal the model's bounding-box diagonal (sets the absolute tolerances).
// Fails for an empty dps, epsilon outside (0, 1], a non-finite or negative
// margin, a non-positive diagonal, or more than 2^31 DPs or witnesses.
// Memory: one list of covered witness indices per DP (4 bytes an entry).
// progress: while coverage lists are built (the first half), then as
// witnesses are owned.
Result<CoverResult> simplify_by_cover(std::span<const DifferentialPoint> dps, double epsilon,
                                      std::span<const CoverWitness> witnesses, double diagonal,
                                      const CoverParams& params = {}, const ProgressFn& progress = {});

// The witnesses' surface samples alone, in order (what covered_samples and
// count_holes_at take).
std::vector<SurfaceSample> witness_samples(std::span<const CoverWitness> witnesses);

// Per sample, 1 when a DP covers it (covers() without margin, as
// count_holes), else 0; on every core.
std::vector<std::uint8_t> covered_samples(std::span<const SurfaceSample> samples, std::span<const DifferentialPoint> dps,
                                          const CoverageTolerance& tol);

// The holes check for such DPs: how many of the samples no DP covers
// (covered_samples).
HolesReport count_holes_at(std::span<const SurfaceSample> samples, std::span<const DifferentialPoint> dps,
                           const CoverageTolerance& tol);

} // namespace dp

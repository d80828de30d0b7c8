// A level-of-detail hierarchy of DPs (store format 1.3, store.hpp): levels
// from coarse (0) to fine, each a hole-free cover of the surface, split into
// nodes of a bounded number of DPs; a node's children cover its region at the
// next level. Two builders fill it: from a patch model (a quadtree per patch
// in (u,v) at fine levels, patches merged at coarse ones; patch_hierarchy.cpp)
// and from a DP set with no patches (meshes, clouds; a k-d split in space;
// dp_set_hierarchy.cpp). hierarchy_store_contents() encodes either.
#pragma once

#include <dp/codec_dpq.hpp>
#include <dp/differential_point.hpp>
#include <dp/error.hpp>
#include <dp/patch.hpp>
#include <dp/progress.hpp>
#include <dp/sampling.hpp>
#include <dp/simplify.hpp>
#include <dp/store.hpp>

#include <cstdint>
#include <span>
#include <string>
#include <vector>

namespace dp {

struct HierarchyParams {
  // A region is split while the DPs it is expected to hold exceed target_node_dps;
  // a node built with more than max_node_dps is split and built again.
  std::uint32_t target_node_dps = 8192;
  std::uint32_t max_node_dps = 16384;
  // Each coarser level multiplies epsilon (capped at 1) and delta by these,
  // and divides the sampling grid by delta_factor. Measured on the teapot
  // at grid 70 (docs/formats.md): delta x 2 a level makes the store 1.53 x
  // the single level, x 2.5 1.34 x, x 3 1.24 x.
  double epsilon_factor = 4.0;
  double delta_factor = 2.5;
  // Levels: 0 picks them (patch models: until the coarsest grid would drop
  // below min_grid, then the coarsest dropped while it holds more than
  // 1 / delta_factor of the next level's DPs, two levels kept; DP sets:
  // until the coarsest level fits one node).
  int levels = 0;
  int min_grid = 4;
  // No level samples coarser than this per patch: a DP covers its sampling
  // cell only where the cell is small against the curvature radius, so a
  // coarse level still samples finely and leaves its reduction to the
  // simplifier (measured: grid 4 left 3e-4 of the teapot uncovered at level 0).
  int min_sampling_grid = 16;
  // Each node is checked against its region's true surface at this many
  // times the finest grid (the holes check's density) and takes back a
  // sampled DP where a check point is left uncovered; 0 skips the check.
  int check_grid_multiple = 4;
  // Radians: a node whose DPs' shading normals stray more than this (RMS)
  // from the surface's is refined while its DPs are over the pixel threshold
  // wide (shading_error_length); 0 leaves the geometric deviation alone.
  double normal_error_reference = 0.0;
};

struct HierarchyNode {
  std::vector<DifferentialPoint> dps; // relative to the hierarchy's origin
  std::uint32_t patch_id = 0;         // the node's first patch (0 for DP sets)
  std::uint32_t parent = k_no_parent; // index into the previous (coarser) level's nodes
  // Model units; never below a child's: the selection's error, the larger of
  // the deviation and shading_error_length (then the children's).
  float geometric_error = 0.0f;
  float deviation = 0.0f;    // model units: the largest dp_geometric_error of its DPs
  float normal_error = 0.0f; // radians: RMS shading_normal_error over its check points (0: not measured)
};

struct HierarchyLevel {
  double epsilon = 0, delta = 0; // what its DPs were made with
  int grid = 0;                  // per-patch sampling grid (patch models), 0 for DP sets
  std::vector<HierarchyNode> nodes; // grouped by parent, parents in order
  std::uint64_t sampled_dps = 0;    // sampled before simplification (patch models)
};

// The DPs of a level, all its nodes together.
std::uint64_t level_dp_count(const HierarchyLevel& level);

struct Hierarchy {
  std::vector<HierarchyLevel> levels; // coarse to fine
  glm::dvec3 origin{0.0};
  bool flipped = false;               // orientation, as SampledModel::flipped
  std::uint32_t patch_count = 0;
};

// A DP's geometric error, model units: how far its flat rectangle stands
// from the surface, the largest height of its osculating paraboloid over
// the rectangle x 1.25 (coverage.hpp's height_bound without its epsilon
// floor). epsilon is unused (the widths already reflect it); kept for callers.
float dp_geometric_error(const DifferentialPoint& dp, double epsilon);

// How far the shading normal of `dp` at the point it covers strays from the
// surface's there, radians in [0, pi]: the angle between model_normal() at
// y's projection on the DP's tangent plane and y.normal (a true normal).
float shading_normal_error(const DifferentialPoint& dp, const SurfaceSample& y);

// The shading error as a length, for the selection's pixel threshold: the
// RMS of the DPs' larger half-widths when normal_error exceeds
// params.normal_error_reference, else 0 (and 0 when that is 0). So a node
// whose DPs shade that far off the surface is refined while its DPs'
// half-widths project over the threshold. A step, not a weight: a coarse
// level's DPs under a pixel shade badly too (the teapot's 60-pixel view:
// 23.7 dB at level 2, 41.0 at the finest), but only the finest level draws
// that view better, at many times the bytes the far view may cost.
float shading_error_length(std::span<const DifferentialPoint> dps, float normal_error, const HierarchyParams& params);

// The number of levels build_patch_hierarchy builds for a finest grid:
// params.levels, or when 0, 1 + floor(log(grid / min_grid) / log(delta_factor))
// (of which it may then drop coarse ones, HierarchyParams::levels).
int patch_hierarchy_levels(int grid, const HierarchyParams& params);

// Builds every level of a patch model: level L-1 samples at sampling.grid
// with sampling.epsilon and delta (its default resolved as sample_model
// does), each coarser one at epsilon x epsilon_factor, delta x delta_factor
// and grid / delta_factor. Every node is sampled and simplified on its own
// region (a sub-domain of one patch, or whole patches), so its DPs cover that
// region whatever its neighbours are drawn at; then checked against the
// region's surface at check_grid_multiple x the finest grid, a sampled DP
// taken back for any point left uncovered. progress: per level.
Result<Hierarchy> build_patch_hierarchy(const Model& model, const SamplingParams& sampling,
                                        const SimplifyParams& simplify, const HierarchyParams& params,
                                        const ProgressFn& progress = {});

// Builds a hierarchy over a DP set without patches: the finest level is the
// set itself (its epsilon and delta), split by a k-d tree into nodes of at
// most params.target_node_dps; each coarser level keeps, node by node, a
// subset of the finer DPs widened to epsilon x epsilon_factor and delta x
// delta_factor that still covers (coverage.hpp) every finer DP's centre and
// every point of `surface` (the input's own samples in the DPs' frame: a
// mesh's vertices and edge midpoints, a cloud's points; empty: the centres
// only), so each level taken whole covers what the finest covers.
// Time: about (DPs + samples) x levels coverage tests.
Result<Hierarchy> build_dp_set_hierarchy(std::span<const DifferentialPoint> dps, double epsilon, double delta,
                                         const glm::dvec3& origin, const HierarchyParams& params,
                                         std::span<const SurfaceSample> surface = {});

// Encodes every node (one chunk each, on every core) into a format 1.3 store:
// the table sorted by level, children contiguous, header epsilon and delta
// those of the finest level. progress: per node.
Result<StoreContents> hierarchy_store_contents(const Hierarchy& hierarchy, const std::string& model_name, Codec codec,
                                               const DpqErrorBounds& dpq_bounds = {}, const ProgressFn& progress = {});

} // namespace dp

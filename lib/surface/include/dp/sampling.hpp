// Sampling a model into differential points: each patch's parameter domain
// on an N x N grid of cell centres, differential geometry per sample, and the
// rectangle half-widths from epsilon and delta.
#pragma once

#include <dp/differential_point.hpp>
#include <dp/edges.hpp>
#include <dp/error.hpp>
#include <dp/patch.hpp>
#include <dp/progress.hpp>

#include <glm/vec3.hpp>

#include <cstdint>
#include <vector>

namespace dp {

enum class Orientation {
  keep,    // normal = pu x pv as the file has it
  flip,    // normal = pv x pu
  outward, // whichever gives the model a positive signed volume
};

struct SamplingParams {
  int grid = 70;                 // samples per patch along u and along v
  double epsilon = 0.1;          // max principal error, (0, 1]
  double delta = 0.0;            // max half-width, model units; <= 0: k_default_delta_spacings * median spacing
  Orientation orientation = Orientation::outward;
  Rgb8 diffuse{200, 180, 150};
  Rgb8 specular{255, 255, 255};
  // The default delta (delta <= 0) for DPs that are all kept (no
  // simplification): each rectangle covers its own sampling cell with a
  // margin (k_dense_delta_margin x the largest half-diagonal between
  // diagonal grid neighbours), not k_default_delta_spacings spacings.
  bool dense = false;
  // Rectangles that cross an open boundary or a crease are clipped there
  // (edges.hpp), once their widths are final. Off by default while the
  // geomdl hierarchy shows holes with it (Hierarchy.GeomdlLevelsAndMixedCutHoleFree:
  // 1e-5 of its points); dpbuild --clip-edges turns it on.
  bool clip_edges = false;
  double crease_degrees = k_default_crease_degrees;
  // Edges found beforehand on a larger model whose patches these are (a
  // region of it, sampled alone): edge_patches[p] is patch p's index there.
  // Null: the edges of the model sampled.
  const EdgeSet* edges = nullptr;
  std::vector<std::uint32_t> edge_patches;
};

// The default delta, in units of the median distance between grid-adjacent
// samples: wide enough that the unsimplified rectangles overlap with room to
// spare (so simplification has something to remove), tied to the grid so the
// default holds at any sampling density and model scale.
inline constexpr double k_default_delta_spacings = 3.0;

// The dense default delta: 1.25 x the largest half-diagonal of a cell (the
// distance between diagonal neighbours' centres over 2), so a rectangle,
// however its principal frame turns against the cell, holds its own cell
// with a quarter to spare, even at the model's largest cell.
inline constexpr double k_dense_delta_margin = 1.25;

struct Bounds {
  glm::dvec3 min{0.0}, max{0.0};
  double diagonal() const;
};

// Bounds of the patches' control points (a superset of the surface, as the
// convex-hull property guarantees for positive weights).
Bounds control_bounds(const Model& model);

// The world point a model's DPs are measured from: the centre of its control
// bounds rounded to a multiple of the power of two at or above their
// diagonal. A model around the world origin keeps origin 0 (its DPs are world
// positions, as before origins existed); a model far from it gets a round
// origin beside it, so relative positions stay within about 1.5 diagonals and
// keep float32's precision relative to the model's size.
glm::dvec3 model_origin(const Model& model);

// The model with every control point x mapped to scale * x + offset (weights
// kept); the model itself, bit for bit, for scale 1 and offset 0.
Model transformed_model(const Model& model, double scale, const glm::dvec3& offset);

// The model in the frame its DPs live in: transformed_model(model, 1, -origin).
// Simplification, coverage and the reference surface evaluate this model,
// never the world one, so no derivative cancels world-sized coordinates.
Model relative_to(const Model& model, const glm::dvec3& origin);

struct SampledModel {
  // DP positions are relative to origin (world = origin + position).
  std::vector<DifferentialPoint> dps;   // patch after patch, u-major within a patch
  std::vector<std::uint32_t> patch_first; // dps of patch p: [patch_first[p], patch_first[p+1])
  double epsilon = 0, delta = 0;        // the values actually used
  int grid = 0;
  bool flipped = false;                 // orientation flipped against pu x pv
  double signed_volume = 0;             // of the pu x pv orientation, model units^3
  glm::dvec3 origin{0.0};               // model_origin() of the sampled model
  std::uint64_t clipped = 0;            // DPs with an edge clip
};

// Samples every patch of relative_to(model, model_origin(model)). Fails
// (never emits NaN/Inf) when a parameter is out of range or a sample has no
// finite frame; the error names the patch and (u,v).
// progress: called per patch.
Result<SampledModel> sample_model(const Model& model, const SamplingParams& params, const ProgressFn& progress = {});

// Turns a DP's normal around, keeping the frame right-handed and the
// curvature signs consistent with the new normal.
void flip_orientation(DifferentialPoint& dp);

} // namespace dp

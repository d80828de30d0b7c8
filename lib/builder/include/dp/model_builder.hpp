// The whole build of a store from a model, as dpbuild runs it by default and
// dpserve runs it for the built-in teapot: sample, simplify (unless asked
// not to), encode every chunk. One function, so the server's default store is
// byte for byte what `dpbuild MODEL` writes.
#pragma once

#include <dp/hierarchy.hpp>
#include <dp/patch.hpp>
#include <dp/progress.hpp>
#include <dp/sampling.hpp>
#include <dp/simplify.hpp>
#include <dp/store.hpp>

#include <functional>
#include <string_view>

namespace dp {

struct BuildOptions {
  SamplingParams sampling;
  bool simplify = true;
  SimplifyParams simplify_params;
  Codec codec = Codec::dpq;
  DpqErrorBounds dpq_bounds; // codec dpq only
  // A multiresolution store (format 1.3 levels, hierarchy.hpp), the default;
  // false: one level of one chunk per patch. Coarser levels come from the
  // simplifier: without simplify, one level; and a grid too small for a
  // second level (patch_hierarchy_levels) writes that same single level.
  bool hierarchy = true;
  HierarchyParams hierarchy_params;
};

enum class BuildStage { sample, simplify, encode };
const char* build_stage_name(BuildStage stage); // "sample", "simplify", "encode"

// Called on the building thread at the start of every stage (fraction 0),
// during it and at its end (fraction 1); stages come in order, simplify only
// when asked for.
using BuildProgressFn = std::function<void(BuildStage stage, double fraction)>;

struct BuiltStore {
  // The DPs the store holds (all sampled ones without simplification); of a
  // hierarchy, its finest level (one patch range for all of them).
  SampledModel stored;
  std::size_t sampled_dps = 0;
  std::uint64_t uncovered_witnesses = 0; // simplify only
  StoreContents contents;
  double seconds_sample = 0, seconds_simplify = 0, seconds_encode = 0; // wall clock
  // A hierarchy: its levels' DP counts, coarse to fine; sampling and
  // simplification run node by node, timed together as seconds_simplify.
  std::vector<std::uint64_t> level_dps;
  // Per level, coarse to fine: its nodes' shading errors (HierarchyNode::
  // normal_error), RMS weighted by DPs, in degrees; 0 where not measured.
  std::vector<double> level_normal_error_degrees;
};

// Fails with the failing stage's error (sampling, simplification or encoding).
Result<BuiltStore> build_store(const Model& model, const BuildOptions& options, const BuildProgressFn& progress = {});

} // namespace dp

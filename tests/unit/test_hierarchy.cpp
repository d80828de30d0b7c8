// The level-of-detail hierarchy (store format 1.3, hierarchy.hpp): the table
// round trips and a broken one is refused naming the rule; older stores read
// as one level; every level of a patch model's hierarchy, and a cut mixing
// levels, is hole-free against the true surface at 4 x the finest grid; a
// DP set without patches builds a valid hierarchy whose every level covers
// the set; a saturated coarsest level is dropped when the levels are picked;
// each node's shading error is measured against the true surface's normals
// and, when weighted, raises the node's selection error.
#include "../lib/error_code.hpp"
#include "mesh_fixtures.hpp"
#include <dp/clip_table.hpp>
#include <dp/bytes.hpp>
#include <dp/codec.hpp>
#include <dp/compare.hpp>
#include <dp/coverage.hpp>
#include <dp/hierarchy.hpp>
#include <dp/model_builder.hpp>
#include <dp/model_io.hpp>
#include <dp/point_simplify.hpp>
#include <dp/store_builder.hpp>

#include <glm/geometric.hpp>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>

namespace dp {
namespace {

struct BuiltHierarchy {
  Model model;
  StoreContents contents;
  std::vector<std::uint8_t> bytes;
  bool flipped = false;
};

BuiltHierarchy build(const char* name, int grid, std::uint32_t node_dps = 8192) {
  BuiltHierarchy b;
  b.model = builtin_model(name).value();
  BuildOptions options;
  options.sampling.grid = grid;
  options.hierarchy = true;
  options.hierarchy_params.target_node_dps = node_dps;
  options.hierarchy_params.max_node_dps = 2 * node_dps;
  Result<BuiltStore> built = build_store(b.model, options);
  EXPECT_TRUE(built.ok()) << (built.ok() ? "" : built.error().describe());
  b.flipped = built.value().stored.flipped;
  b.contents = built.value().contents;
  b.bytes = serialize_store(b.contents).value();
  return b;
}

std::vector<DifferentialPoint> decode(const StoreView& view, std::span<const std::uint32_t> nodes) {
  std::vector<DifferentialPoint> all, one;
  for (std::uint32_t i : nodes) {
    Status s = decode_chunk(view, i, one);
    EXPECT_TRUE(s.ok()) << s.error().describe();
    all.insert(all.end(), one.begin(), one.end());
  }
  return all;
}

double holes(const BuiltHierarchy& b, const StoreView& view, std::span<const std::uint32_t> nodes, int grid) {
  double epsilon = 0; // the coarsest epsilon among the nodes: the most lenient height bound drawn
  for (std::uint32_t i : nodes) epsilon = std::max(epsilon, view.chunks()[i].epsilon);
  const Model relative = relative_to(b.model, view.header().origin);
  Result<HolesReport> r = count_holes(relative, grid, b.flipped, decode(view, nodes),
                                      default_coverage_tolerance(control_bounds(b.model).diagonal(), epsilon));
  EXPECT_TRUE(r.ok());
  return r.ok() ? r.value().fraction() : 1.0;
}

std::vector<std::uint32_t> level_nodes(const StoreView& view, std::uint32_t level) {
  const LevelRange r = level_range(view.chunks(), level);
  std::vector<std::uint32_t> out;
  for (std::uint32_t i = r.first; i < r.end; ++i) out.push_back(i);
  return out;
}

// A cut mixing levels: an only child is always refined; of several
// siblings the first, third, ... are refined to the next level, the others drawn.
void mixed_cut(const StoreView& view, std::uint32_t i, bool refine, std::vector<std::uint32_t>& cut) {
  const ChunkInfo& c = view.chunks()[i];
  if (c.child_count == 0 || !refine) {
    cut.push_back(i);
    return;
  }
  for (std::uint32_t k = 0; k < c.child_count; ++k)
    mixed_cut(view, c.first_child + k, c.child_count == 1 || k % 2 == 0, cut);
}

void expect_hole_free_levels(const char* name, int grid, std::uint32_t node_dps) {
  const BuiltHierarchy b = build(name, grid, node_dps);
  const StoreView view = StoreView::parse(b.bytes, name).value();
  const StoreHeader& h = view.header();
  EXPECT_EQ(h.version_minor, k_clip_table_store_minor - 1); // no DP clipped: written as 1.3
  ASSERT_GE(h.level_count, 2u) << name;
  std::uint64_t previous = 0;
  for (std::uint32_t l = 0; l < h.level_count; ++l) {
    const std::vector<std::uint32_t> nodes = level_nodes(view, l);
    std::uint64_t dps = 0;
    for (std::uint32_t i : nodes) {
      dps += view.chunks()[i].dp_count;
      EXPECT_LE(view.chunks()[i].dp_count, 2 * node_dps) << name << " level " << l;
    }
    EXPECT_GT(dps, previous) << name << ": level " << l << " is not finer than the one above";
    previous = dps;
    EXPECT_EQ(holes(b, view, nodes, 4 * grid), 0.0) << name << " level " << l;
  }
  std::vector<std::uint32_t> cut;
  for (std::uint32_t i : level_nodes(view, 0)) mixed_cut(view, i, true, cut);
  std::vector<bool> levels(h.level_count, false);
  for (std::uint32_t i : cut) levels[view.chunks()[i].level] = true;
  EXPECT_GE(std::count(levels.begin(), levels.end(), true), 2) << name << ": the cut mixes levels";
  EXPECT_EQ(holes(b, view, cut, 4 * grid), 0.0) << name << ": a cut mixing levels";
}

// Small nodes, so that levels above the finest have several nodes to mix.
TEST(Hierarchy, TeapotLevelsAndMixedCutHoleFree) { expect_hole_free_levels("teapot", 40, 256); }
TEST(Hierarchy, Sphere8LevelsAndMixedCutHoleFree) { expect_hole_free_levels("sphere8", 48, 64); }
TEST(Hierarchy, GeomdlLevelsAndMixedCutHoleFree) { expect_hole_free_levels("geomdl_surface01", 64, 128); }

// The finest level splits patches into (u,v) quadrants when they are large,
// and the coarse levels merge patches: the root level holds fewer nodes than patches.
TEST(Hierarchy, QuadtreeAtFineLevelsPatchesMergedAtCoarse) {
  const BuiltHierarchy b = build("sphere8", 96, 128);
  const StoreView view = StoreView::parse(b.bytes, "sphere8").value();
  const LevelRange root = level_range(view.chunks(), 0);
  const LevelRange finest = level_range(view.chunks(), view.header().level_count - 1);
  EXPECT_LT(root.end - root.first, 8u);
  EXPECT_GT(finest.end - finest.first, 8u) << "patches split into quadrants";
  for (std::uint32_t i = root.first; i < root.end; ++i) EXPECT_EQ(view.chunks()[i].parent, k_no_parent);
  // The error shrinks from the root to the leaves.
  EXPECT_GT(view.chunks()[root.first].geometric_error, view.chunks()[finest.first].geometric_error);
}

TEST(Hierarchy, TableRoundTripsAndBrokenRulesAreRefused) {
  const BuiltHierarchy b = build("sphere8", 32, 512);
  const StoreView view = StoreView::parse(b.bytes, "mem").value();
  ASSERT_EQ(view.chunks().size(), b.contents.chunks.size());
  for (std::size_t i = 0; i < view.chunks().size(); ++i) {
    const ChunkInfo &a = view.chunks()[i], &c = b.contents.chunks[i];
    EXPECT_EQ(a.level, c.level);
    EXPECT_EQ(a.parent, c.parent);
    EXPECT_EQ(a.first_child, c.first_child);
    EXPECT_EQ(a.child_count, c.child_count);
    EXPECT_EQ(a.geometric_error, c.geometric_error);
    EXPECT_EQ(a.epsilon, c.epsilon);
    EXPECT_EQ(a.delta, c.delta);
  }
  ASSERT_TRUE(check_hierarchy(b.contents.chunks, b.contents.header.level_count).ok());
  const std::uint32_t leaf = std::uint32_t(b.contents.chunks.size() - 1);
  auto refused = [&](auto mutate, const char* rule) {
    std::vector<ChunkInfo> t = b.contents.chunks;
    mutate(t);
    const Status s = check_hierarchy(t, b.contents.header.level_count);
    EXPECT_EQ(test::error_code(s), ErrorCode::corrupt) << rule;
    EXPECT_NE(test::error_message(s).find(rule), std::string::npos) << test::error_message(s);
    StoreContents c = b.contents;
    c.chunks = t;
    EXPECT_EQ(test::error_code(serialize_store(c)), ErrorCode::corrupt) << rule;
  };
  refused([&](auto& t) { t[leaf].parent = 0; }, "parent");
  refused([&](auto& t) { t[leaf].geometric_error = 1e30f; }, "geometric error");
  refused([&](auto& t) { t[leaf].level = 0; }, "sorted by level");
  refused([&](auto& t) { t[0].child_count = 0; }, "children");
  refused([&](auto& t) { t[1].parent = k_no_parent; }, "root");
  // The table read from a file with its checksums resealed is refused the same way.
  std::vector<std::uint8_t> bytes = b.bytes;
  const std::size_t entry = k_store_header_bytes + leaf * k_store_chunk_entry_bytes;
  std::uint32_t zero = 0;
  std::memcpy(bytes.data() + entry + 88, &zero, 4); // the leaf's parent field
  const std::size_t table_bytes = b.contents.chunks.size() * k_store_chunk_entry_bytes;
  const std::uint64_t table_sum = checksum64(std::span(bytes).subspan(k_store_header_bytes, table_bytes));
  std::memcpy(bytes.data() + 120, &table_sum, 8);
  const std::uint64_t header_sum = checksum64(std::span(bytes).subspan(0, k_store_header_bytes - 8));
  std::memcpy(bytes.data() + k_store_header_bytes - 8, &header_sum, 8);
  Result<StoreView> damaged = StoreView::parse(bytes, "mem");
  EXPECT_EQ(test::error_code(damaged), ErrorCode::corrupt);
  EXPECT_NE(test::error_message(damaged).find("chunk " + std::to_string(leaf)), std::string::npos)
      << test::error_message(damaged);
}

// A format 1.2 store (one chunk per patch) reads as one level: every chunk a
// root and a leaf with the header's epsilon and delta.
TEST(Hierarchy, Format12ReadsAsOneLevel) {
  SamplingParams sp;
  sp.grid = 8;
  const SampledModel s = sample_model(builtin_model("sphere8").value(), sp).value();
  StoreContents contents = build_store_contents(s, "sphere8", Codec::dpq).value();
  contents.header.version_minor = 2;
  const std::vector<std::uint8_t> bytes = serialize_store(contents).value();
  EXPECT_EQ(bytes.size(), k_store_header_bytes + contents.chunks.size() * k_store_chunk_entry_bytes_1_2 +
                              [&] {
                                std::size_t n = 0;
                                for (const auto& p : contents.payloads) n += p.size();
                                return n;
                              }());
  const StoreView view = StoreView::parse(bytes, "mem").value();
  EXPECT_EQ(view.header().level_count, 1u);
  for (const ChunkInfo& c : view.chunks()) {
    EXPECT_EQ(c.level, 0);
    EXPECT_EQ(c.parent, k_no_parent);
    EXPECT_EQ(c.child_count, 0);
    EXPECT_EQ(c.epsilon, view.header().epsilon);
    EXPECT_EQ(c.delta, view.header().delta);
  }
  std::vector<DifferentialPoint> dps;
  ASSERT_TRUE(decode_chunk(view, 0, dps).ok());
  EXPECT_EQ(dps.size(), contents.chunks[0].dp_count);
  // A hierarchy cannot be written as 1.2.
  BuiltHierarchy h = build("sphere8", 16, 256);
  h.contents.header.version_minor = 2;
  EXPECT_EQ(test::error_code(serialize_store(h.contents)), ErrorCode::invalid_argument);
}

// A DP set whose patch ids are all zero (a sampled sphere, unsimplified, as
// a mesh or a cloud gives): a valid hierarchy, nodes bounded, every level
// covering every DP centre of the set.
TEST(Hierarchy, PatchFreeDpSetBuildsValidHierarchy) {
  SamplingParams sp;
  sp.grid = 32;
  const SampledModel s = sample_model(builtin_model("sphere8").value(), sp).value();
  HierarchyParams params;
  params.target_node_dps = 256;
  Result<Hierarchy> h = build_dp_set_hierarchy(s.dps, s.epsilon, s.delta, s.origin, params);
  ASSERT_TRUE(h.ok()) << h.error().describe();
  ASSERT_GE(h.value().levels.size(), 3u);
  const double diagonal = control_bounds(builtin_model("sphere8").value()).diagonal();
  std::size_t previous = 0;
  for (const HierarchyLevel& level : h.value().levels) {
    std::vector<DifferentialPoint> all;
    for (const HierarchyNode& n : level.nodes) all.insert(all.end(), n.dps.begin(), n.dps.end());
    EXPECT_GT(all.size(), previous);
    previous = all.size();
    const CoverageTolerance tol = default_coverage_tolerance(diagonal, level.epsilon);
    std::size_t uncovered = 0;
    for (const DifferentialPoint& w : s.dps) {
      bool hit = false;
      for (const DifferentialPoint& q : all)
        if (covers(q, SurfaceSample{w.position, w.normal}, tol)) {
          hit = true;
          break;
        }
      uncovered += !hit;
    }
    EXPECT_EQ(uncovered, 0u) << "level at epsilon " << level.epsilon;
  }
  for (const HierarchyNode& n : h.value().levels.back().nodes) EXPECT_LE(n.dps.size(), params.target_node_dps);
  Result<StoreContents> contents = hierarchy_store_contents(h.value(), "cloud", Codec::dpq);
  ASSERT_TRUE(contents.ok()) << contents.error().describe();
  const std::vector<std::uint8_t> bytes = serialize_store(contents.value()).value();
  Result<StoreView> view = StoreView::parse(bytes, "cloud");
  ASSERT_TRUE(view.ok()) << view.error().describe();
  EXPECT_EQ(view.value().header().level_count, h.value().levels.size());
  for (const ChunkInfo& c : view.value().chunks()) EXPECT_EQ(c.patch_id, 0u);
  EXPECT_EQ(test::error_code(build_dp_set_hierarchy({}, 0.1, 1.0, {}, params)), ErrorCode::invalid_argument);
}

// The default teapot (grid 70) would have four levels, the two coarsest both
// sampled at min_sampling_grid: the coarsest, not delta_factor times smaller
// than the next, is dropped when the levels are picked, kept when asked for.
TEST(Hierarchy, SaturatedCoarsestLevelDroppedWhenLevelsArePicked) {
  const Model teapot = builtin_model("teapot").value();
  BuildOptions picked;
  ASSERT_TRUE(picked.hierarchy) << "the hierarchy is the default";
  ASSERT_EQ(patch_hierarchy_levels(picked.sampling.grid, picked.hierarchy_params), 4);
  Result<BuiltStore> p = build_store(teapot, picked);
  ASSERT_TRUE(p.ok()) << p.error().describe();
  const std::vector<std::uint64_t>& lp = p.value().level_dps;
  ASSERT_EQ(lp.size(), 3u);
  EXPECT_LE(double(lp[0]) * picked.hierarchy_params.delta_factor, double(lp[1]));
  EXPECT_EQ(p.value().contents.header.level_count, 3u);
  ASSERT_TRUE(check_hierarchy(p.value().contents.chunks, 3).ok());

  BuildOptions four = picked;
  four.hierarchy_params.levels = 4;
  Result<BuiltStore> f = build_store(teapot, four);
  ASSERT_TRUE(f.ok()) << f.error().describe();
  const std::vector<std::uint64_t>& lf = f.value().level_dps;
  ASSERT_EQ(lf.size(), 4u);
  EXPECT_GT(double(lf[0]) * four.hierarchy_params.delta_factor, double(lf[1])) << "the level the rule drops";
  // The levels kept are the same build: the picked hierarchy is the four less their coarsest.
  EXPECT_EQ(std::vector<std::uint64_t>(lf.begin() + 1, lf.end()), lp);
}

// The shading normal model against an exact sphere (dp-method.md section 11:
// 1.57 degrees at the edge of an epsilon-0.1 rectangle), and its error as a length.
TEST(Hierarchy, ShadingNormalErrorOfASphereDp) {
  const double radius = 2.0, a = std::sqrt(2.0 * 0.1 - 0.01);
  DifferentialPoint dp;
  dp.position = {0.0f, 0.0f, float(radius)};
  dp.k_u = dp.k_v = float(-1.0 / radius); // outward normal, convex
  dp.lambda_u = dp.lambda_v = float(a * radius);
  const auto at = [&](double theta) {
    const glm::vec3 n(float(std::sin(theta)), 0.0f, float(std::cos(theta)));
    return SurfaceSample{float(radius) * n, n};
  };
  EXPECT_NEAR(shading_normal_error(dp, at(0.0)), 0.0, 1e-6);
  // At the rectangle's edge u = a R: the model tilts by atan(theta), the sphere by theta.
  const double edge = std::asin(a);
  EXPECT_NEAR(shading_normal_error(dp, at(edge)), edge - std::atan(edge), 1e-5);
  EXPECT_NEAR(shading_normal_error(dp, at(edge)) * 180.0 / M_PI, 1.57, 0.01);
  EXPECT_LT(shading_normal_error(dp, at(0.5 * edge)), shading_normal_error(dp, at(edge)));

  HierarchyParams off, on;
  on.normal_error_reference = 0.02;
  const std::vector<DifferentialPoint> dps{dp, dp};
  EXPECT_EQ(shading_error_length(dps, 0.04f, off), 0.0f) << "off: the deviation alone";
  EXPECT_NEAR(shading_error_length(dps, 0.04f, on), a * radius, 1e-6) << "over the reference: the half-width";
  EXPECT_EQ(shading_error_length(dps, 0.01f, on), 0.0f) << "under the reference";
  EXPECT_EQ(shading_error_length({}, 0.04f, on), 0.0f);
}

// Every node of a teapot hierarchy measures its shading error at its check
// points: finite, and larger at the coarse levels (larger rectangles, larger
// epsilon) than at the finest; weighted, it raises the selection error of
// the nodes whose DPs turn their normals most, and the table stays valid.
TEST(Hierarchy, ShadingErrorMeasuredAndWeighted) {
  const Model teapot = builtin_model("teapot").value();
  SamplingParams sampling;
  sampling.grid = 40;
  HierarchyParams params;
  params.target_node_dps = 256;
  params.max_node_dps = 512;
  const Hierarchy plain = build_patch_hierarchy(teapot, sampling, SimplifyParams{}, params).value();
  ASSERT_GE(plain.levels.size(), 2u);
  const auto rms = [](const HierarchyLevel& level) {
    double s = 0, n = 0;
    for (const HierarchyNode& node : level.nodes) {
      s += double(node.normal_error) * node.normal_error * double(node.dps.size());
      n += double(node.dps.size());
    }
    return std::sqrt(s / n);
  };
  for (const HierarchyLevel& level : plain.levels)
    for (const HierarchyNode& node : level.nodes) {
      EXPECT_TRUE(std::isfinite(node.normal_error) && node.normal_error >= 0.0f);
      EXPECT_GE(node.geometric_error, node.deviation);
    }
  EXPECT_GT(rms(plain.levels.front()), 2.0 * rms(plain.levels.back()));
  for (const HierarchyNode& node : plain.levels.back().nodes) EXPECT_EQ(node.geometric_error, node.deviation);

  params.normal_error_reference = 0.5 * M_PI / 180.0;
  const Hierarchy weighted = build_patch_hierarchy(teapot, sampling, SimplifyParams{}, params).value();
  ASSERT_EQ(weighted.levels.size(), plain.levels.size());
  int raised = 0;
  for (std::size_t l = 0; l < weighted.levels.size(); ++l) {
    ASSERT_EQ(weighted.levels[l].nodes.size(), plain.levels[l].nodes.size()) << "the same DPs, only the error differs";
    for (std::size_t k = 0; k < weighted.levels[l].nodes.size(); ++k) {
      const HierarchyNode& n = weighted.levels[l].nodes[k];
      EXPECT_EQ(n.deviation, plain.levels[l].nodes[k].deviation);
      EXPECT_EQ(n.normal_error, plain.levels[l].nodes[k].normal_error);
      EXPECT_GE(n.geometric_error, shading_error_length(n.dps, n.normal_error, params));
      raised += n.geometric_error > plain.levels[l].nodes[k].geometric_error;
    }
  }
  EXPECT_GT(raised, 0);
  const StoreContents contents = hierarchy_store_contents(weighted, "teapot", Codec::dpq).value();
  EXPECT_TRUE(check_hierarchy(contents.chunks, std::uint32_t(weighted.levels.size())).ok());
}

// A simplified mesh's DPs (a jittered torus through the estimator, the
// sampler and the simplifier, as dpbuild does) and its witnesses (vertices
// and edge midpoints): given them, every level of the hierarchy covers each
// witness, not just the DP centres.
TEST(Hierarchy, DpSetHierarchyCoversTheGivenSurfaceSamplesAtEveryLevel) {
  const test::TruthSet torus = test::torus_mesh(48, 120, 0.3);
  const CurvatureEstimate est = estimate_curvature(torus.set, {}).value();
  const SampledModel sampled = sample_point_set(torus.set, est, {}).value();
  const SampledModel s = simplify_point_samples(torus.set, est, sampled, {}).value();
  ASSERT_LT(s.dps.size(), torus.set.positions.size() / 2) << "simplified";
  const std::vector<SurfaceSample> surface = witness_samples(point_set_witnesses(torus.set, est, s.origin));
  HierarchyParams params;
  params.target_node_dps = 128;
  const double diagonal = point_set_diagonal(torus.set);
  // Witnesses no DP of a level covers, per level.
  auto uncovered_per_level = [&](const Hierarchy& h) {
    std::vector<std::size_t> out;
    for (const HierarchyLevel& level : h.levels) {
      std::vector<DifferentialPoint> all;
      for (const HierarchyNode& n : level.nodes) all.insert(all.end(), n.dps.begin(), n.dps.end());
      out.push_back(count_holes_at(surface, all, default_coverage_tolerance(diagonal, level.epsilon)).uncovered);
    }
    return out;
  };
  Result<Hierarchy> with = build_dp_set_hierarchy(s.dps, s.epsilon, s.delta, s.origin, params, surface);
  ASSERT_TRUE(with.ok()) << with.error().describe();
  ASSERT_GE(with.value().levels.size(), 3u);
  const std::vector<std::size_t> covered_all = uncovered_per_level(with.value());
  for (std::size_t l = 0; l < covered_all.size(); ++l) EXPECT_EQ(covered_all[l], 0u) << "level " << l;
  // Without them the coarse levels cover the DP centres only, and miss witnesses between them.
  Result<Hierarchy> without = build_dp_set_hierarchy(s.dps, s.epsilon, s.delta, s.origin, params);
  ASSERT_TRUE(without.ok());
  const std::vector<std::size_t> centres_only = uncovered_per_level(without.value());
  EXPECT_EQ(centres_only.back(), 0u);
  std::size_t missed = 0;
  for (std::size_t n : centres_only) missed += n;
  EXPECT_GT(missed, 0u) << "the witnesses do not tell the two apart";
}

// The benchmark's baseline: the finest level as a single-level store holds
// the same DPs, one chunk per patch, within the codec's bound of the source.
TEST(Hierarchy, FinestLevelAsSingleLevelStore) {
  const BuiltHierarchy b = build("teapot", 24, 256);
  const StoreView view = StoreView::parse(b.bytes, "teapot").value();
  const std::uint32_t finest = view.header().level_count - 1;
  Result<StoreContents> single = level_store_contents(view, finest);
  ASSERT_TRUE(single.ok()) << single.error().describe();
  const std::vector<std::uint8_t> bytes = serialize_store(single.value()).value();
  Result<StoreView> out = StoreView::parse(bytes, "single");
  ASSERT_TRUE(out.ok()) << out.error().describe();
  const StoreHeader& h = out.value().header();
  EXPECT_EQ(h.level_count, 1u);
  EXPECT_EQ(h.chunk_count, view.header().patch_count);
  const std::vector<std::uint32_t> nodes = level_nodes(view, finest);
  std::uint64_t dps = 0;
  for (std::uint32_t i : nodes) dps += view.chunks()[i].dp_count;
  EXPECT_EQ(h.dp_count, dps);
  EXPECT_EQ(h.epsilon, view.chunks()[nodes.front()].epsilon);
  EXPECT_EQ(h.delta, view.chunks()[nodes.front()].delta);
  EXPECT_TRUE(check_hierarchy(out.value().chunks(), 1).ok());
  // Chunk p holds exactly patch p's finest nodes, each DP within the dpq bounds of its source.
  const double diagonal = glm::length(view.header().bounds_max - view.header().bounds_min);
  for (std::uint32_t p = 0; p < h.chunk_count; ++p) {
    std::vector<std::uint32_t> of_patch;
    for (std::uint32_t i : nodes)
      if (view.chunks()[i].patch_id == p) of_patch.push_back(i);
    const std::vector<DifferentialPoint> source = decode(view, of_patch);
    std::vector<DifferentialPoint> written;
    ASSERT_TRUE(decode_chunk(out.value(), p, written).ok());
    ASSERT_EQ(written.size(), source.size()) << "patch " << p;
    CompareStats stats;
    compare_dps(source, written, DpqErrorBounds{}.curvature_floor_fraction / diagonal, stats);
    EXPECT_EQ(stats.unmatched, 0u) << "patch " << p;
    EXPECT_LE(stats.max_position_error, 2.0 * view.header().dpq.position_step) << "patch " << p;
  }
  EXPECT_EQ(test::error_code(level_store_contents(view, view.header().level_count)), ErrorCode::invalid_argument);
}

} // namespace
} // namespace dp

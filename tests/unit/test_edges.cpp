// Edge-clipped rectangles (edges.hpp, clip_table.hpp, coverage.hpp): codes,
// edge detection on a model whose edges are known, coverage of the clipped
// rectangle, the side table through every codec, and refusals of damaged tables.
#include "../lib/edge_models.hpp"
#include "../lib/error_code.hpp"
#include <dp/clip_table.hpp>
#include <dp/codec.hpp>
#include <dp/coverage.hpp>
#include <dp/edges.hpp>
#include <dp/model_io.hpp>
#include <dp/sampling.hpp>
#include <dp/store_builder.hpp>

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>

namespace dp {
namespace {

TEST(EdgeClip, CodesNeverFallShortAndStepByAFifteenth) {
  for (float lambda : {0.01f, 0.05f, 1.0f, 3.7f})
    for (int k = 0; k <= 200; ++k) {
      const float extent = lambda * float(k) / 180.0f; // past lambda too
      const int code = clip_code_for(extent, lambda);
      ASSERT_GE(code, 0);
      ASSERT_LE(code, k_clip_steps);
      DifferentialPoint q;
      q.lambda_u = q.lambda_v = lambda;
      set_clip_code(q, RectSide::minus_v, code);
      EXPECT_EQ(clip_code(q, RectSide::minus_v), code);
      EXPECT_EQ(clip_code(q, RectSide::plus_u), 0);
      const float kept = clip_extent(q, RectSide::minus_v);
      EXPECT_GE(kept, std::min(extent, lambda)) << lambda << " " << extent;
      EXPECT_LE(kept, std::min(extent, lambda) + lambda / float(k_clip_steps) * 1.0001f) << lambda << " " << extent;
    }
}

TEST(EdgeClip, OpenBoxHasOpenTopAndCreasedSides) {
  const EdgeSet edges = find_clip_edges(test::open_box());
  // Four open sides (the top rim) and eight creases seen from both faces: 16 sides of 65 points,
  // less the lone corner points, every other side point shared.
  EXPECT_EQ(edges.open_points, 4u * 65u);
  EXPECT_EQ(edges.crease_points, 16u * 65u);
  EXPECT_EQ(edges.shared_points, 0u);
  // A smooth surface has none: the sphere's patches meet without a crease and close up.
  const EdgeSet sphere = find_clip_edges(builtin_model("sphere8").value());
  EXPECT_EQ(sphere.open_points + sphere.crease_points, 0u);
  EXPECT_GT(sphere.shared_points, 0u);
}

// Grid 20 on a 2-wide face: cells of 0.1, delta 0.25 reaches 2.5 cells.
SamplingParams box_params(bool clip) {
  SamplingParams p;
  p.grid = 20;
  p.delta = 0.25;
  p.orientation = Orientation::keep;
  p.clip_edges = clip;
  return p;
}

TEST(EdgeClip, BoxRectanglesStopAtTheEdgesAndCoverEverything) {
  const Model box = test::open_box();
  const SampledModel s = sample_model(box, box_params(true)).value();
  // At least every DP of each face's outer ring of cells is clipped (half a cell from an edge,
  // its rectangle reaches 2.5 cells past it whatever its frame's turn): 5 faces x 76.
  EXPECT_GE(s.clipped, 5u * 76u);
  // No side's midpoint of any DP reaches past the box's face it lies in by more than `step`.
  for (std::size_t p = 0; p < 5; ++p)
    for (std::uint32_t i = s.patch_first[p]; i < s.patch_first[p + 1]; ++i) {
      const DifferentialPoint& q = s.dps[i];
      // A code step, the 3% slack and the quarter-cell step of the own-patch check (sampling.cpp).
      const float step = q.lambda_u / float(k_clip_steps) + 0.03f * q.lambda_u + 0.025f + 1e-5f;
      for (int side = 0; side < 4; ++side) {
        const glm::vec3 dir = (side < 2 ? q.dir_u : q.dir_v) * (side % 2 == 0 ? 1.0f : -1.0f);
        const glm::vec3 corner = q.position + clip_extent(q, RectSide(side)) * dir;
        for (int k = 0; k < 3; ++k) ASSERT_LE(std::fabs(corner[k]), 1.0f + step) << "patch " << p << " dp " << i;
      }
    }
  const CoverageTolerance tol = default_coverage_tolerance(control_bounds(box).diagonal(), s.epsilon);
  EXPECT_EQ(count_holes(box, 80, s.flipped, s.dps, tol).value().uncovered, 0u);
  // Unclipped, the same DPs reach 2.5 cells past every edge.
  const SampledModel whole = sample_model(box, box_params(false)).value();
  EXPECT_EQ(whole.clipped, 0u);
  float overhang = 0.0f;
  for (const DifferentialPoint& q : whole.dps)
    for (int k = 0; k < 3; ++k)
      overhang = std::max(overhang, std::fabs(q.position[k]) + q.lambda_u - 1.0f);
  EXPECT_GT(overhang, 0.2f);
}

TEST(EdgeClip, CoverageTestsTheClippedRectangle) {
  DifferentialPoint q;
  q.lambda_u = q.lambda_v = 1.0f;
  set_clip_code(q, RectSide::plus_u, 10); // +u keeps 1/3
  const CoverageTolerance tol = default_coverage_tolerance(1.0, 0.1);
  auto at = [](float a, float b) { return SurfaceSample{{a, b, 0.0f}, {0.0f, 0.0f, 1.0f}}; };
  EXPECT_TRUE(covers(q, at(0.3f, 0.9f), tol));
  EXPECT_FALSE(covers(q, at(0.4f, 0.0f), tol));
  EXPECT_TRUE(covers(q, at(-0.95f, -0.95f), tol));
  EXPECT_FALSE(covers(q, at(-1.05f, 0.0f), tol));
}

TEST(EdgeClip, EveryCodecCarriesTheClipsExactly) {
  const SampledModel s = sample_model(test::open_box(), box_params(true)).value();
  std::map<std::pair<int, int>, int> want; // clip codes by count
  for (const DifferentialPoint& q : s.dps) ++want[{q.clip[0], q.clip[1]}];
  for (Codec codec : {Codec::raw, Codec::dpq, Codec::draco, Codec::meshopt}) {
    const StoreContents contents = build_store_contents(s, "box", codec).value();
    const std::vector<std::uint8_t> bytes = serialize_store(contents).value();
    const StoreView view = StoreView::parse(bytes, "box").value();
    EXPECT_EQ(view.header().version_minor, k_store_version_minor);
    std::map<std::pair<int, int>, int> got;
    std::vector<DifferentialPoint> dps;
    for (std::size_t i = 0; i < view.chunks().size(); ++i) {
      ASSERT_TRUE(decode_chunk(view, i, dps).ok()) << codec_name(codec);
      for (const DifferentialPoint& q : dps) {
        ++got[{q.clip[0], q.clip[1]}];
        // The decoded DP's clip is that of the sampled DP nearest it (the codec moved it a little).
        const auto nearest = std::min_element(s.dps.begin(), s.dps.end(), [&](const auto& a, const auto& b) {
          return glm::length(a.position - q.position) + (glm::dot(a.normal, q.normal) > 0 ? 0.0f : 10.0f) <
                 glm::length(b.position - q.position) + (glm::dot(b.normal, q.normal) > 0 ? 0.0f : 10.0f);
        });
        ASSERT_EQ(nearest->clip[0], q.clip[0]) << codec_name(codec);
        ASSERT_EQ(nearest->clip[1], q.clip[1]) << codec_name(codec);
      }
    }
    EXPECT_EQ(got, want) << codec_name(codec);
  }
}

TEST(ClipTable, RoundTripAndNamedRefusals) {
  std::vector<DifferentialPoint> dps(300);
  set_clip_code(dps[0], RectSide::plus_u, 3);
  set_clip_code(dps[7], RectSide::minus_v, 15);
  set_clip_code(dps[299], RectSide::minus_u, 1);
  std::vector<std::uint8_t> payload = {1, 2, 3};
  append_clip_table(std::span<const DifferentialPoint>(dps), payload);
  std::vector<ClipEntry> entries;
  ASSERT_EQ(read_clip_table(payload, 300, entries).value(), 3u);
  ASSERT_EQ(entries.size(), 3u);
  std::vector<DifferentialPoint> back(300);
  apply_clip_table(entries, back);
  for (std::size_t i = 0; i < 300; ++i) EXPECT_TRUE(bitwise_equal(back[i], dps[i])) << i;
  // Too few DPs for the named indices, a flipped version, a length past the payload, a short payload.
  EXPECT_EQ(test::error_code(read_clip_table(payload, 299, entries)), ErrorCode::corrupt);
  std::vector<std::uint8_t> bad = payload;
  bad[3] = 2;
  EXPECT_EQ(test::error_code(read_clip_table(bad, 300, entries)), ErrorCode::corrupt);
  bad = payload;
  bad.back() = 0x7f;
  EXPECT_EQ(test::error_code(read_clip_table(bad, 300, entries)), ErrorCode::corrupt);
  EXPECT_EQ(test::error_code(read_clip_table(std::span(payload).first(4), 300, entries)), ErrorCode::truncated);
  // An entry whose clip is zero is refused (one encoding per table).
  std::vector<std::uint8_t> zero = {1, 1, 0, 0, 0, 7, 0, 0, 0};
  EXPECT_EQ(test::error_code(read_clip_table(zero, 10, entries)), ErrorCode::corrupt);
}

} // namespace
} // namespace dp

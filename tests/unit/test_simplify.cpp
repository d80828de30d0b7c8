// Simplification: fewer DPs, and no holes — checked against the true surface
// at the witness density and at densities that share no points with it.
#include "analytic_surfaces.hpp"

#include "../lib/error_code.hpp"
#include <dp/coverage.hpp>
#include <dp/model_io.hpp>
#include <dp/sampling.hpp>
#include <dp/simplify.hpp>

#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>

namespace dp {
namespace {

struct Outcome {
  SampledModel sampled, kept;
  SimplifyResult result;
};

Outcome run(const Model& model, int grid, double delta = 0.0, bool across = true,
            std::size_t tile_dps = SimplifyParams{}.tile_dps) {
  SamplingParams sp;
  sp.grid = grid;
  sp.delta = delta;
  Outcome o;
  o.sampled = sample_model(model, sp).value();
  SimplifyParams params;
  params.across_patches = across;
  params.tile_dps = tile_dps;
  Result<SimplifyResult> r = simplify(model, o.sampled, params);
  EXPECT_TRUE(r.ok()) << (r.ok() ? "" : r.error().describe());
  o.result = r.value();
  o.kept = select_dps(o.sampled, o.result.kept);
  return o;
}

double holes(const Model& model, const SampledModel& s, int grid) {
  Result<HolesReport> r =
      count_holes(relative_to(model, s.origin), grid, s.flipped, s.dps,
                  default_coverage_tolerance(control_bounds(model).diagonal(), s.epsilon));
  EXPECT_TRUE(r.ok());
  return r.value().fraction();
}

// Holes are checked at the witness density (4x) and at 3.3x and 5x, whose
// samples never coincide with a witness.
void expect_no_holes(const Model& model, const Outcome& o, const char* what) {
  const int g = o.sampled.grid;
  for (int holes_grid : {4 * g, g * 33 / 10, 5 * g}) {
    EXPECT_EQ(holes(model, o.sampled, holes_grid), 0.0) << what << ": unsimplified, holes grid " << holes_grid;
    EXPECT_EQ(holes(model, o.kept, holes_grid), 0.0) << what << ": simplified, holes grid " << holes_grid;
  }
}

Model single(const Patch& p) { return Model{"patch", {p}}; }

// Measured at grid 24 (576 DPs): sphere keeps 48, torus 151, cylinder 37,
// saddle 44, plane 33. Bound: at most 1.25x that (a simplification that
// stopped early fails), and no holes (one that removed too much fails).
TEST(Simplify, AnalyticSurfacesLoseDpsButNoSurface) {
  struct Case {
    const char* name;
    Model model;
    std::size_t measured_kept;
  };
  const Case cases[] = {{"sphere", single(test::sphere(1.0)), 48},
                        {"torus", single(test::torus(3.0, 1.0)), 151},
                        {"cylinder", single(test::cylinder(1.0, 3.0)), 37},
                        {"saddle", single(test::saddle()), 44},
                        {"plane", single(test::plane()), 33}};
  for (const auto& [name, model, measured_kept] : cases) {
    const Outcome o = run(model, 24);
    std::printf("%s: %zu of %zu kept\n", name, o.kept.dps.size(), o.sampled.dps.size());
    EXPECT_LE(o.kept.dps.size(), measured_kept * 5 / 4) << name;
    EXPECT_GT(o.kept.dps.size(), 0u);
    EXPECT_EQ(o.result.kept.size() + o.result.prune_order.size(), o.sampled.dps.size());
    for (const DifferentialPoint& dp : o.kept.dps) ASSERT_TRUE(is_finite(dp)) << name;
    expect_no_holes(model, o, name);
  }
}

TEST(Simplify, PlaneIsLimitedByDeltaAndTerminates) {
  const Model model = single(test::plane());
  // A delta of a quarter of the side: a handful of rectangles must cover the plane.
  const Outcome o = run(model, 40, 0.75);
  for (const DifferentialPoint& dp : o.kept.dps) {
    EXPECT_EQ(dp.k_u, 0.0f);
    EXPECT_FLOAT_EQ(dp.lambda_u, 0.75f);
  }
  std::printf("plane: %zu of %zu kept\n", o.kept.dps.size(), o.sampled.dps.size());
  EXPECT_LE(o.kept.dps.size(), 29u); // measured 23 of 1600; 1.25x
  expect_no_holes(model, o, "plane");
}

TEST(Simplify, DegenerateTeapotPatches) {
  const Model teapot = builtin_model("teapot").value();
  Model poles{"poles", {}};
  for (int p : {20, 21, 22, 23, 28, 29, 30, 31}) poles.patches.push_back(teapot.patches[std::size_t(p)]);
  const Outcome o = run(poles, 30);
  std::printf("poles: %zu of %zu kept\n", o.kept.dps.size(), o.sampled.dps.size());
  EXPECT_LE(o.kept.dps.size(), 1733u); // measured 1386 of 7200; 1.25x
  for (const DifferentialPoint& dp : o.kept.dps) ASSERT_TRUE(is_finite(dp));
  expect_no_holes(poles, o, "teapot pole patches");
}

TEST(Simplify, TeapotAcrossPatchBordersBeatsWithinPatches) {
  const Model teapot = builtin_model("teapot").value();
  const Outcome across = run(teapot, 24, 0.0, true);
  const Outcome within = run(teapot, 24, 0.0, false);
  std::printf("across %zu, within %zu of %zu\n", across.kept.dps.size(), within.kept.dps.size(), across.sampled.dps.size());
  // Measured 2389 across, 2648 within (of 18432): across keeps at most 95% of within.
  EXPECT_LE(across.kept.dps.size() * 100, within.kept.dps.size() * 95);
  expect_no_holes(teapot, across, "teapot across");
  expect_no_holes(teapot, within, "teapot within");
}

// Tiles: teapot grid 24 (18,432 DPs, 576 a patch) in tiles of 3 patches and
// in blocks of a ninth of a patch (tile_dps 256: blocks of 8 x 8, 288 tiles), against one tile for the whole
// model. The fix-up along the tile borders must leave no holes and keep the
// count within 3% of the single pass. About a minute of CPU: in the
// SimplifyTeapot suite, which ctest runs as simplify.teapot (optimised build
// only), not among the unit tests that also run under the sanitizers.
TEST(SimplifyTeapot, TilesWithBorderFixupMatchOnePass) {
  const Model teapot = builtin_model("teapot").value();
  const Outcome one = run(teapot, 24, 0.0, true, std::size_t(1) << 31);
  EXPECT_EQ(one.result.tiles, 1u);
  EXPECT_EQ(one.result.border_candidates, 0u);
  for (std::size_t tile_dps : {std::size_t(3 * 576), std::size_t(256)}) {
    const Outcome tiled = run(teapot, 24, 0.0, true, tile_dps);
    std::printf("tiles of %zu DPs: %zu tiles, %zu kept (one tile: %zu), %llu border candidates\n", tile_dps,
                tiled.result.tiles, tiled.kept.dps.size(), one.kept.dps.size(),
                (unsigned long long)tiled.result.border_candidates);
    EXPECT_GT(tiled.result.tiles, 1u);
    EXPECT_GT(tiled.result.border_candidates, 0u);
    EXPECT_EQ(tiled.result.kept.size() + tiled.result.prune_order.size(), tiled.sampled.dps.size());
    EXPECT_LE(tiled.kept.dps.size() * 100, one.kept.dps.size() * 103) << tile_dps;
    expect_no_holes(teapot, tiled, "teapot tiled");
  }
}

// A patch split into blocks, within patches: the fix-up joins the blocks of
// one patch but never lets one patch cover another.
TEST(Simplify, TiledWithinPatchesStaysWithinPatches) {
  const Model sphere = builtin_model("sphere8").value();
  const Outcome tiled = run(sphere, 30, 0.0, false, 400); // blocks of 10 x 10 cells
  const Outcome one = run(sphere, 30, 0.0, false, std::size_t(1) << 31);
  EXPECT_GT(tiled.result.tiles, sphere.patches.size());
  EXPECT_LE(tiled.kept.dps.size() * 100, one.kept.dps.size() * 103);
  expect_no_holes(sphere, tiled, "sphere8 tiled within patches");
}

TEST(Simplify, IsDeterministic) {
  const Model model = builtin_model("sphere8").value();
  const Outcome a = run(model, 20), b = run(model, 20);
  EXPECT_EQ(a.result.kept, b.result.kept);
  EXPECT_EQ(a.result.prune_order, b.result.prune_order);
  // Tiles run on all threads: one thread gives the same result.
  const Outcome tiled = run(model, 20, 0.0, true, 200); // blocks of 7 x 7 cells
  setenv("DP_THREADS", "1", 1);
  const Outcome serial = run(model, 20, 0.0, true, 200);
  unsetenv("DP_THREADS");
  EXPECT_GT(tiled.result.tiles, 1u);
  EXPECT_EQ(tiled.result.kept, serial.result.kept);
  EXPECT_EQ(tiled.result.prune_order, serial.result.prune_order);
}

TEST(Simplify, RejectsMismatchedInput) {
  const Model teapot = builtin_model("teapot").value();
  const Model sphere = builtin_model("sphere8").value();
  SamplingParams sp;
  sp.grid = 8;
  const SampledModel s = sample_model(sphere, sp).value();
  EXPECT_EQ(test::error_code(simplify(teapot, s, SimplifyParams{})), ErrorCode::invalid_argument); // samples of another model
  SimplifyParams bad;
  bad.witness_density = 0;
  EXPECT_EQ(test::error_code(simplify(sphere, s, bad)), ErrorCode::invalid_argument);
}

// The full-size teapot at the default settings (label `simplify`: too slow for the sanitizer pass).
TEST(SimplifyTeapot, Grid70DefaultsReduceBeyondThePaperWithZeroHoles) {
  if (!std::getenv("DP_SLOW_TESTS")) GTEST_SKIP() << "set DP_SLOW_TESTS=1 (ctest runs it as simplify.teapot)";
  const Model teapot = builtin_model("teapot").value();
  const Outcome o = run(teapot, 70);
  EXPECT_EQ(o.sampled.dps.size(), 156800u);
  // The paper: 156,800 -> 25,713 (6.1x).
  std::printf("teapot grid 70: %zu of %zu kept\n", o.kept.dps.size(), o.sampled.dps.size());
  EXPECT_GT(double(o.sampled.dps.size()) / double(o.kept.dps.size()), 6.1);
  EXPECT_LE(o.kept.dps.size(), 15715u); // measured 12,572 (12.5x); 1.25x
  expect_no_holes(teapot, o, "teapot grid 70");
}

} // namespace
} // namespace dp

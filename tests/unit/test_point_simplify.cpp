// Simplification of mesh and cloud DPs against the input (point_simplify.hpp,
// simplify_cover.hpp): every witness stays covered, far fewer DPs remain, and
// the holes check counts what a set of DPs leaves uncovered.
#include "../lib/error_code.hpp"
#include "mesh_fixtures.hpp"

#include <dp/point_simplify.hpp>

#include <gtest/gtest.h>

namespace dp {
namespace {

struct Built {
  PointSet set;
  CurvatureEstimate est;
  SampledModel sampled;
};

Built build(const PointSet& set) {
  Built b{set, estimate_curvature(set, {}).value(), {}};
  b.sampled = sample_point_set(b.set, b.est, {}).value();
  return b;
}

void expect_simplified_covers(const Built& b, double min_reduction) {
  PointSimplifyStats stats;
  const Result<SampledModel> s = simplify_point_samples(b.set, b.est, b.sampled, {}, &stats);
  ASSERT_TRUE(s.ok()) << s.error().describe();
  const std::vector<CoverWitness> w = point_set_witnesses(b.set, b.est, b.sampled.origin);
  EXPECT_EQ(stats.cover.witnesses, w.size());
  EXPECT_EQ(stats.cover.uncovered_witnesses, 0u) << "every witness has a DP that covers it";
  const double reduction = double(b.sampled.dps.size()) / double(s.value().dps.size());
  std::printf("  %zu -> %zu DPs (%.2fx), %zu witnesses\n", b.sampled.dps.size(), s.value().dps.size(), reduction, w.size());
  EXPECT_GE(reduction, min_reduction);
  const HolesReport holes = count_holes_at(witness_samples(w), s.value().dps,
                                           default_coverage_tolerance(point_set_diagonal(b.set), b.sampled.epsilon));
  EXPECT_EQ(holes.uncovered, 0u) << "of " << holes.samples;
  EXPECT_EQ(s.value().patch_first.front(), 0u);
  EXPECT_EQ(s.value().patch_first.back(), s.value().dps.size());
}

TEST(PointSimplify, TorusMeshKeepsEveryWitnessCovered) {
  expect_simplified_covers(build(test::torus_mesh(40, 100, 0.3).set), 3.0);
}

TEST(PointSimplify, TorusCloudKeepsEveryWitnessCovered) {
  expect_simplified_covers(build(test::torus_cloud(8000, 0.0).set), 3.0);
}

TEST(PointSimplify, MeshWitnessesAreVerticesAndEdgeMidpoints) {
  PointSet quad;
  quad.positions = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}};
  quad.triangles = {{0, 1, 2}, {0, 2, 3}};
  CurvatureEstimate est;
  est.frames.resize(4);
  const std::vector<CoverWitness> w = point_set_witnesses(quad, est, glm::dvec3(0.0));
  ASSERT_EQ(w.size(), 4u + 5u);
  for (const CoverWitness& x : w) {
    EXPECT_NEAR(x.sample.normal.z, 1.0f, 1e-6f);
    // Half the circumradius of a quarter of a right triangle with legs 1: sqrt(2) / 4.
    EXPECT_NEAR(x.margin, std::sqrt(2.0) / 4.0, 1e-6);
  }
  EXPECT_EQ(w[4].sample.position, glm::vec3(0.5f, 0.0f, 0.0f)); // edge (0, 1) first
}

TEST(PointSimplify, HolesCountsWhatNoDpCovers) {
  DifferentialPoint d;
  d.lambda_u = d.lambda_v = 1.0f;
  const std::vector<DifferentialPoint> dps{d};
  const std::vector<SurfaceSample> samples{{{0.5f, 0.5f, 0.0f}, {0, 0, 1}},
                                           {{1.5f, 0.0f, 0.0f}, {0, 0, 1}},  // outside the rectangle
                                           {{0.0f, 0.0f, 0.0f}, {0, 0, -1}}}; // the other side
  const HolesReport r = count_holes_at(samples, dps, default_coverage_tolerance(2.0, 0.1));
  EXPECT_EQ(r.samples, 3u);
  EXPECT_EQ(r.uncovered, 2u);
  EXPECT_EQ(count_holes_at(samples, {}, default_coverage_tolerance(2.0, 0.1)).uncovered, 3u);
}

TEST(PointSimplify, RefusesBadInput) {
  const std::vector<DifferentialPoint> dps(1);
  const std::vector<CoverWitness> bad{{{{0, 0, 0}, {0, 0, 1}}, -1.0f}};
  const auto refused = [](const auto& r, const char* what) {
    EXPECT_EQ(test::error_code(r), ErrorCode::invalid_argument) << what;
    EXPECT_NE(test::error_message(r).find(what), std::string::npos) << test::error_message(r);
  };
  refused(simplify_by_cover(dps, 0.1, bad, 1.0), "bad margin");
  refused(simplify_by_cover({}, 0.1, {}, 1.0), "no DPs");
  refused(simplify_by_cover(dps, 0.0, {}, 1.0), "epsilon");
  refused(simplify_by_cover(dps, 0.1, {}, 0.0), "diagonal");
}

} // namespace
} // namespace dp

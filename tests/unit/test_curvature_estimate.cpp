// The curvature estimator against ground truth: jittered torus meshes and
// clouds (clean and noisy), a jittered icosphere, and degenerate inputs.
// Each bound is the required figure; the measured value is in the
// comment beside it, so the margin can be read off.
#include "mesh_fixtures.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <map>

namespace dp::test {

TruthSet jittered_icosphere(double rad, int levels, double jitter, unsigned seed) {
  const double a = (1 + std::sqrt(5.0)) / 2;
  std::vector<glm::dvec3> v = {{-1, a, 0}, {1, a, 0}, {-1, -a, 0}, {1, -a, 0}, {0, -1, a}, {0, 1, a},
                               {0, -1, -a}, {0, 1, -a}, {a, 0, -1}, {a, 0, 1}, {-a, 0, -1}, {-a, 0, 1}};
  std::vector<std::array<std::uint32_t, 3>> f = {{0, 11, 5}, {0, 5, 1}, {0, 1, 7}, {0, 7, 10}, {0, 10, 11}, {1, 5, 9}, {5, 11, 4},
                                                 {11, 10, 2}, {10, 7, 6}, {7, 1, 8}, {3, 9, 4}, {3, 4, 2}, {3, 2, 6}, {3, 6, 8},
                                                 {3, 8, 9}, {4, 9, 5}, {2, 4, 11}, {6, 2, 10}, {8, 6, 7}, {9, 8, 1}};
  for (auto& p : v) p = glm::normalize(p);
  for (int l = 0; l < levels; ++l) {
    std::map<std::pair<std::uint32_t, std::uint32_t>, std::uint32_t> mid;
    auto m = [&](std::uint32_t i, std::uint32_t j) {
      const auto key = std::minmax(i, j);
      const auto [it, fresh] = mid.try_emplace({key.first, key.second}, static_cast<std::uint32_t>(v.size()));
      if (fresh) v.push_back(glm::normalize(v[i] + v[j]));
      return it->second;
    };
    std::vector<std::array<std::uint32_t, 3>> g;
    for (const auto& t : f) {
      const std::uint32_t ab = m(t[0], t[1]), bc = m(t[1], t[2]), ca = m(t[2], t[0]);
      g.push_back({t[0], ab, ca}); g.push_back({ab, t[1], bc}); g.push_back({ca, bc, t[2]}); g.push_back({ab, bc, ca});
    }
    f = g;
  }
  const double edge = 1.1 / std::pow(2.0, levels); // unit-sphere edge length, about
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-jitter * edge, jitter * edge);
  TruthSet ts;
  ts.max_abs_k = 1.0 / rad;
  for (auto p : v) {
    p = glm::normalize(p + glm::dvec3(u(rng), u(rng), u(rng)));
    SurfaceFrame fr;
    fr.position = rad * p;
    fr.normal = p;
    fr.k_u = fr.k_v = -1.0 / rad;
    ts.truth.push_back(fr);
    ts.set.positions.push_back(rad * p);
  }
  ts.set.triangles = f;
  return ts;
}

ErrorFigures compare(const CurvatureEstimate& est, const TruthSet& ts, double gap) {
  ErrorFigures e;
  double sq = 0, dir = 0, nor = 0;
  std::size_t ndir = 0;
  for (std::size_t i = 0; i < ts.truth.size(); ++i) {
    const SurfaceFrame& t = ts.truth[i];
    const SurfaceFrame& f = est.frames[i];
    sq += (f.k_u - t.k_u) * (f.k_u - t.k_u) + (f.k_v - t.k_v) * (f.k_v - t.k_v);
    const double c = glm::dot(f.normal, t.normal);
    if (c < 0) ++e.flipped;
    nor += std::acos(std::min(1.0, std::fabs(c)));
    if (std::fabs(t.k_u - t.k_v) > gap) {
      dir += std::acos(std::min(1.0, std::fabs(glm::dot(f.dir_u, t.dir_u))));
      ++ndir;
    }
  }
  const double n = static_cast<double>(ts.truth.size());
  e.curvature_rms = std::sqrt(sq / (2 * n)) / ts.max_abs_k;
  e.normal_mean_deg = nor / n * 180 / k_pi;
  e.direction_mean_deg = ndir ? dir / static_cast<double>(ndir) * 180 / k_pi : 0.0;
  return e;
}

namespace {

ErrorFigures run(const TruthSet& ts, EstimatorParams p, const char* name) {
  p.threads = 2;
  const Result<CurvatureEstimate> est = estimate_curvature(ts.set, p);
  EXPECT_TRUE(est.ok());
  if (!est.ok()) return {};
  const ErrorFigures e = compare(est.value(), ts, 0.5);
  std::printf("%s: %zu points, spacing %.5f radius %.5f degree %d: curvature RMS %.3f%%, direction %.3f deg, normal %.3f deg, %zu flipped, %zu fallbacks\n",
              name, ts.truth.size(), est.value().spacing, est.value().radius, est.value().degree, 100 * e.curvature_rms,
              e.direction_mean_deg, e.normal_mean_deg, e.flipped, est.value().fallbacks);
  for (const SurfaceFrame& f : est.value().frames) {
    EXPECT_TRUE(std::isfinite(f.k_u) && std::isfinite(f.k_v) && std::isfinite(f.normal.x));
    EXPECT_GE(std::fabs(f.k_u), std::fabs(f.k_v));
    EXPECT_LT(glm::length(glm::cross(f.dir_u, f.dir_v) - f.normal), 1e-9);
  }
  return e;
}

} // namespace

// Measured (RelWithDebInfo, 2 threads): 1.02% curvature, 0.14 deg directions, radius 3.0 spacings.
TEST(CurvatureEstimate, JitteredTorusMesh8k) {
  const ErrorFigures e = run(torus_mesh(57, 141, 0.3), {}, "torus mesh 8k");
  EXPECT_LE(e.curvature_rms, 0.02);
  EXPECT_LE(e.direction_mean_deg, 1.0);
  EXPECT_EQ(e.flipped, 0u);
}

// Measured: 0.28% curvature, 0.05 deg directions.
TEST(CurvatureEstimate, JitteredTorusMesh32k) {
  const ErrorFigures e = run(torus_mesh(113, 283, 0.3), {}, "torus mesh 32k");
  EXPECT_LE(e.curvature_rms, 0.008);
  EXPECT_LE(e.direction_mean_deg, 1.0);
  EXPECT_EQ(e.flipped, 0u);
}

// Measured: 2.37% curvature (radius chosen 7.2 spacings, noise estimated 0.049 spacings).
TEST(CurvatureEstimate, TorusMesh32kNormalNoise) {
  const double edge = 2 * k_pi * 0.4 / 113;
  const ErrorFigures e = run(torus_mesh(113, 283, 0.3, 0.05 * edge), {}, "torus mesh 32k, normal noise 0.05 edge");
  EXPECT_LE(e.curvature_rms, 0.20);
  EXPECT_EQ(e.flipped, 0u);
}

// Measured: 0.21% curvature; the signs are the convention's (k = -1/R outward).
TEST(CurvatureEstimate, JitteredIcosphere) {
  const ErrorFigures e = run(jittered_icosphere(2.0, 5, 0.25), {}, "icosphere");
  EXPECT_LE(e.curvature_rms, 0.01);
  EXPECT_EQ(e.flipped, 0u);
}

// A fixed radius is the radius used; an invalid parameter is refused.
TEST(CurvatureEstimate, ParametersHonouredAndChecked) {
  const TruthSet ts = torus_mesh(30, 60, 0.3);
  EstimatorParams p;
  p.radius = 0.123;
  const Result<CurvatureEstimate> fixed = estimate_curvature(ts.set, p);
  ASSERT_TRUE(fixed.ok());
  EXPECT_EQ(fixed.value().radius, 0.123);
  p.degree = 4;
  EXPECT_EQ(estimate_curvature(ts.set, p).error().code, ErrorCode::invalid_argument);
  EXPECT_EQ(estimate_curvature(PointSet{}, {}).error().code, ErrorCode::invalid_argument);
}

void expect_all_finite(const CurvatureEstimate& est, std::size_t n) {
  ASSERT_EQ(est.frames.size(), n);
  for (const SurfaceFrame& f : est.frames) {
    EXPECT_TRUE(std::isfinite(f.k_u) && std::isfinite(f.k_v));
    EXPECT_NEAR(glm::length(f.normal), 1.0, 1e-9);
    EXPECT_LT(glm::length(glm::cross(f.dir_u, f.dir_v) - f.normal), 1e-9);
  }
}

// Duplicates, a flat open square (boundary), an isolated point, a lone point:
// every frame finite, the flat ones with zero curvature.
TEST(CurvatureEstimate, DegenerateInputsGiveFiniteFrames) {
  PointSet flat;
  for (int i = 0; i < 20; ++i)
    for (int j = 0; j < 20; ++j) flat.positions.push_back({0.1 * i, 0.1 * j, 0.0});
  for (int d = 0; d < 30; ++d) flat.positions.push_back({0.5, 0.5, 0.0}); // duplicates
  flat.positions.push_back({50, 50, 50});                                 // isolated
  const Result<CurvatureEstimate> est = estimate_curvature(flat, {});
  ASSERT_TRUE(est.ok());
  expect_all_finite(est.value(), flat.positions.size());
  for (std::size_t i = 0; i < 400; ++i) EXPECT_LT(std::fabs(est.value().frames[i].k_u), 1e-6) << i;
  PointSet same;
  same.positions.assign(40, glm::dvec3(1, 2, 3));
  const Result<CurvatureEstimate> s = estimate_curvature(same, {});
  ASSERT_TRUE(s.ok());
  expect_all_finite(s.value(), 40);
  EXPECT_EQ(s.value().fallbacks, 40u);
  PointSet one;
  one.positions.push_back({1, 1, 1});
  const Result<CurvatureEstimate> o = estimate_curvature(one, {});
  ASSERT_TRUE(o.ok());
  expect_all_finite(o.value(), 1);
}

// The 100k clouds: seconds each, so run as ctest mesh.curvature_clouds, not in the unit pass.
// Measured: clean 0.23% (radius 3.1 spacings); noise 0.1 spacing 1.98% (radius 12.0,
// noise estimated 0.102); noise 0.3 spacing 3.15% (radius 13.8, noise estimated 0.292).
TEST(CurvatureCloud, Torus100kClean) {
  const ErrorFigures e = run(torus_cloud(100000, 0.0), {}, "torus cloud 100k");
  EXPECT_LE(e.curvature_rms, 0.015);
  EXPECT_LE(e.direction_mean_deg, 1.0);
  EXPECT_EQ(e.flipped, 0u);
}

double cloud_spacing() { return std::sqrt(4 * k_pi * k_pi * 1.0 * 0.4 / 100000); }

TEST(CurvatureCloud, Torus100kNoiseTenthSpacing) {
  const ErrorFigures e = run(torus_cloud(100000, 0.1 * cloud_spacing()), {}, "torus cloud 100k, noise 0.1 spacing");
  EXPECT_LE(e.curvature_rms, 0.12);
  EXPECT_EQ(e.flipped, 0u);
}

TEST(CurvatureCloud, Torus100kNoiseThreeTenthsSpacing) {
  const ErrorFigures e = run(torus_cloud(100000, 0.3 * cloud_spacing()), {}, "torus cloud 100k, noise 0.3 spacing");
  EXPECT_LE(e.curvature_rms, 0.15);
  EXPECT_EQ(e.flipped, 0u);
}

} // namespace dp::test

// The sampler's fast path (cell centres evaluated and framed in lanes)
// against a straightforward reference: at every cell centre, evaluate_grid()
// at that one point, frame_from_derivatives() and, where it refuses (singular
// points), surface_frame(): the scalar path the sampler took before the
// lanes, one point at a time, rounded to float32, with the widths and the orientation the
// sampler reports. The DPs must agree bit for bit, on the built-in models, a
// warped one, exact analytic surfaces (umbilics, flat points, poles, knot
// spans changing within a lane block) and random rational B-spline patches
// with random knots, weights and parameter sub-domains (so the cell centres
// fall at arbitrary (u,v)).
#include "analytic_surfaces.hpp"

#include <dp/geometry.hpp>
#include <dp/model_io.hpp>
#include <dp/sampling.hpp>
#include <dp/warp.hpp>

#include <glm/geometric.hpp>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <span>
#include <string>
#include <vector>

namespace dp {
namespace {

// The DP the sampler must give at (u,v) of a patch of the relative model.
DifferentialPoint reference_dp(const Patch& patch, double u, double v, const SampledModel& s,
                               const SamplingParams& params) {
  SurfaceDerivatives d;
  evaluate_grid(patch, std::span<const double>(&u, 1), std::span<const double>(&v, 1), std::span(&d, 1));
  SurfaceFrame f;
  if (!frame_from_derivatives(d, 1, f)) {
    const Result<SurfaceFrame> r = surface_frame(patch, u, v, 1);
    EXPECT_TRUE(r.ok()) << (r.ok() ? "" : r.error().describe());
    if (r.ok()) f = r.value();
  }
  DifferentialPoint dp;
  dp.position = glm::vec3(f.position);
  dp.normal = glm::vec3(f.normal);
  dp.dir_u = glm::vec3(f.dir_u);
  dp.dir_v = glm::vec3(f.dir_v);
  dp.k_u = float(f.k_u);
  dp.k_v = float(f.k_v);
  if (std::fabs(dp.k_v) > std::fabs(dp.k_u)) dp.k_v = std::copysign(std::fabs(dp.k_u), dp.k_v);
  dp.diffuse = params.diffuse;
  dp.specular = params.specular;
  dp.lambda_u = half_width(dp.k_u, s.epsilon, s.delta);
  dp.lambda_v = half_width(dp.k_v, s.epsilon, s.delta);
  if (s.flipped) flip_orientation(dp);
  return dp;
}

// 3 x the median distance between grid-adjacent samples, computed plainly.
double reference_delta(const SampledModel& s, std::size_t n) {
  std::vector<float> d2;
  for (std::size_t p = 0; p + 1 < s.patch_first.size(); ++p) {
    const DifferentialPoint* dps = s.dps.data() + s.patch_first[p];
    for (std::size_t i = 0; i < n; ++i)
      for (std::size_t j = 0; j < n; ++j) {
        const glm::vec3 x = dps[i * n + j].position;
        if (i + 1 < n) d2.push_back(glm::dot(dps[(i + 1) * n + j].position - x, dps[(i + 1) * n + j].position - x));
        if (j + 1 < n) d2.push_back(glm::dot(dps[i * n + j + 1].position - x, dps[i * n + j + 1].position - x));
      }
  }
  std::nth_element(d2.begin(), d2.begin() + std::ptrdiff_t(d2.size() / 2), d2.end());
  return k_default_delta_spacings * std::sqrt(double(d2[d2.size() / 2]));
}

// Samples the model and compares every DP with reference_dp; returns how many differ.
std::size_t expect_reference(const Model& model, const SamplingParams& params, const std::string& what) {
  const Result<SampledModel> r = sample_model(model, params);
  EXPECT_TRUE(r.ok()) << what << ": " << (r.ok() ? "" : r.error().describe());
  if (!r.ok()) return 1;
  const SampledModel& s = r.value();
  const Model rel = relative_to(model, s.origin);
  const std::size_t n = std::size_t(params.grid);
  std::size_t differ = 0;
  for (std::size_t p = 0; p < rel.patches.size(); ++p) {
    const Patch& patch = rel.patches[p];
    const double du = (patch.u1 - patch.u0) / double(n), dv = (patch.v1 - patch.v0) / double(n);
    for (std::size_t i = 0; i < n; ++i)
      for (std::size_t j = 0; j < n; ++j) {
        const double u = patch.u0 + (double(i) + 0.5) * du, v = patch.v0 + (double(j) + 0.5) * dv;
        const DifferentialPoint& got = s.dps[s.patch_first[p] + i * n + j];
        EXPECT_TRUE(is_finite(got)) << what << " patch " << p << " (" << i << ", " << j << ")";
        if (bitwise_equal(got, reference_dp(patch, u, v, s, params))) continue;
        if (++differ <= 3)
          ADD_FAILURE() << what << ": patch " << p << " cell (" << i << ", " << j << ") differs from the reference";
      }
  }
  if (params.delta <= 0.0 && !params.dense) {
    EXPECT_EQ(s.delta, reference_delta(s, n)) << what;
  }
  return differ;
}

// A random rational B-spline patch: degrees 1..4, random knot spans (some
// repeated knots), random weights in [0.5, 2], a wavy control net, and a
// random sub-rectangle of the knot range as its domain.
Patch random_patch(std::mt19937_64& rng) {
  std::uniform_int_distribution<int> degree(1, 4), extra(0, 5);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const int pu = degree(rng), pv = degree(rng), cu = pu + 1 + extra(rng), cv = pv + 1 + extra(rng);
  // Clamped: p + 1 zeros, interior knots rising by random steps (a step of
  // 0, a double knot, now and then but never twice running), p + 1 equal ends.
  auto knots = [&](int p, int count) {
    std::vector<double> k(std::size_t(count + p + 1), 0.0);
    double t = 0.0;
    bool repeated = false;
    for (std::size_t i = std::size_t(p) + 1; i < std::size_t(count); ++i) {
      repeated = !repeated && i > std::size_t(p) + 1 && unit(rng) < 0.2;
      if (!repeated) t += 0.2 + unit(rng);
      k[i] = t;
    }
    t += 0.2 + unit(rng);
    for (std::size_t i = std::size_t(count); i < k.size(); ++i) k[i] = t;
    return k;
  };
  std::vector<double> ku = knots(pu, cu), kv = knots(pv, cv);
  std::vector<glm::dvec3> points;
  std::vector<double> weights;
  for (int i = 0; i < cu; ++i)
    for (int j = 0; j < cv; ++j) {
      points.emplace_back(i + 0.3 * unit(rng), j + 0.3 * unit(rng), std::sin(1.3 * i) * std::cos(0.7 * j) + unit(rng));
      weights.push_back(0.5 + 1.5 * unit(rng));
    }
  Result<Patch> made = make_bspline_patch(pu, pv, cu, cv, ku, kv, points, weights);
  EXPECT_TRUE(made.ok()) << (made.ok() ? "" : made.error().describe());
  Patch patch = made.value();
  const double a = unit(rng), b = unit(rng), c = unit(rng), d = unit(rng);
  const double su = patch.u1 - patch.u0, sv = patch.v1 - patch.v0;
  patch.u0 += 0.3 * std::min(a, b) * su, patch.u1 -= 0.3 * (1.0 - std::max(a, b)) * su;
  patch.v0 += 0.3 * std::min(c, d) * sv, patch.v1 -= 0.3 * (1.0 - std::max(c, d)) * sv;
  return patch;
}

TEST(Sampling, BuiltinModelsEqualTheScalarReferenceBitForBit) {
  SamplingParams params;
  for (const char* name : {"teapot", "geomdl_surface01", "sphere8"})
    for (int grid : {1, 7, 13, 24}) {
      params.grid = grid;
      if (grid == 1) params.delta = 0.05; // a 1 x 1 grid has no spacing to take delta from
      else params.delta = 0.0;
      EXPECT_EQ(expect_reference(builtin_model(name).value(), params, std::string(name) + " grid " + std::to_string(grid)),
                0u);
    }
}

TEST(Sampling, WarpedDenseAndFlippedModelsEqualTheScalarReference) {
  SamplingParams params;
  params.grid = 19;
  EXPECT_EQ(expect_reference(warp_model(builtin_model("teapot").value(), 5), params, "warped teapot"), 0u);
  params.dense = true;
  params.orientation = Orientation::flip;
  EXPECT_EQ(expect_reference(warp_model(builtin_model("geomdl_surface01").value(), 9), params, "warped geomdl, dense"),
            0u);
}

// Umbilics everywhere (sphere, with poles and repeated knots), flat points
// (plane), a saddle, a torus and a cylinder: the lanes' selects for the
// umbilic and swap branches, and the scalar path for the poles.
TEST(Sampling, AnalyticSurfacesEqualTheScalarReferenceAndStayFinite) {
  const std::vector<std::pair<std::string, Patch>> surfaces = {
      {"sphere", test::sphere(2.0)},   {"plane", test::plane()},           {"saddle", test::saddle()},
      {"torus", test::torus(3.0, 1.0)}, {"cylinder", test::cylinder(1.0, 2.0)}};
  SamplingParams params;
  for (const auto& [name, patch] : surfaces)
    for (int grid : {9, 16, 33}) {
      params.grid = grid;
      EXPECT_EQ(expect_reference(Model{name, {patch}}, params, name + " grid " + std::to_string(grid)), 0u);
    }
}

TEST(Sampling, RandomRationalPatchesEqualTheScalarReference) {
  std::mt19937_64 rng(20261218);
  SamplingParams params;
  for (int trial = 0; trial < 12; ++trial) {
    Model model{"random", {}};
    for (int p = 0; p < 3; ++p) model.patches.push_back(random_patch(rng));
    params.grid = 5 + trial * 3;
    EXPECT_EQ(expect_reference(model, params, "random trial " + std::to_string(trial)), 0u);
  }
}

} // namespace
} // namespace dp

// Exactness of the patch evaluator: Bezier against the Bernstein sum, the
// derivatives against finite differences, the grid path against the point path.
#include "analytic_surfaces.hpp"

#include "../lib/error_code.hpp"
#include <dp/patch.hpp>

#include <glm/geometric.hpp>

#include <random>

namespace dp {
namespace {

double binomial(int n, int k) {
  double r = 1;
  for (int i = 1; i <= k; ++i) r = r * (n - k + i) / i;
  return r;
}

double bernstein(int n, int i, double t) { return binomial(n, i) * std::pow(t, i) * std::pow(1 - t, n - i); }

Patch random_patch(std::mt19937& rng, int du, int dv, bool rational) {
  std::uniform_real_distribution<double> coord(-2, 2), weight(0.3, 3);
  std::vector<glm::dvec3> pts;
  std::vector<double> w;
  for (int k = 0; k < (du + 1) * (dv + 1); ++k) {
    pts.emplace_back(coord(rng), coord(rng), coord(rng));
    w.push_back(rational ? weight(rng) : 1.0);
  }
  return make_bezier_patch(du, dv, pts, w).value();
}

TEST(Patch, BezierMatchesBernsteinSum) {
  std::mt19937 rng(1);
  for (int du = 1; du <= 5; ++du)
    for (int dv = 1; dv <= 4; ++dv) {
      const Patch patch = random_patch(rng, du, dv, true);
      for (double u : {0.0, 0.13, 0.5, 0.97, 1.0})
        for (double v : {0.0, 0.31, 0.77, 1.0}) {
          glm::dvec3 num(0.0);
          double den = 0;
          for (int i = 0; i <= du; ++i)
            for (int j = 0; j <= dv; ++j) {
              const glm::dvec4& c = patch.control[std::size_t(i * (dv + 1) + j)];
              const double b = bernstein(du, i, u) * bernstein(dv, j, v);
              num += b * glm::dvec3(c);
              den += b * c.w;
            }
          const glm::dvec3 expected = num / den;
          EXPECT_LT(glm::length(evaluate(patch, u, v).p - expected), 1e-12) << du << "x" << dv << " at " << u << "," << v;
        }
    }
}

// Central differences of order 2 with step h: error O(h^2); the derivative
// being checked is exact, so the agreement must improve as h shrinks.
TEST(Patch, DerivativesMatchFiniteDifferences) {
  std::mt19937 rng(2);
  for (int trial = 0; trial < 40; ++trial) {
    const Patch patch = random_patch(rng, 1 + trial % 4, 1 + (trial / 4) % 4, trial % 2 == 0);
    std::uniform_real_distribution<double> param(0.05, 0.95);
    const double u = param(rng), v = param(rng), h = 1e-5;
    const SurfaceDerivatives d = evaluate(patch, u, v);
    auto P = [&](double a, double b) { return evaluate(patch, a, b).p; };
    auto Pu = [&](double a, double b) { return evaluate(patch, a, b).pu; };
    auto Pv = [&](double a, double b) { return evaluate(patch, a, b).pv; };
    const double scale = 1.0 + glm::length(d.pu) + glm::length(d.pv) + glm::length(d.puu) + glm::length(d.pvv);
    EXPECT_LT(glm::length((P(u + h, v) - P(u - h, v)) / (2 * h) - d.pu), 1e-6 * scale);
    EXPECT_LT(glm::length((P(u, v + h) - P(u, v - h)) / (2 * h) - d.pv), 1e-6 * scale);
    EXPECT_LT(glm::length((Pu(u + h, v) - Pu(u - h, v)) / (2 * h) - d.puu), 1e-5 * scale);
    EXPECT_LT(glm::length((Pv(u, v + h) - Pv(u, v - h)) / (2 * h) - d.pvv), 1e-5 * scale);
    EXPECT_LT(glm::length((Pu(u, v + h) - Pu(u, v - h)) / (2 * h) - d.puv), 1e-5 * scale);
    EXPECT_LT(glm::length((Pv(u + h, v) - Pv(u - h, v)) / (2 * h) - d.puv), 1e-5 * scale);
  }
}

TEST(Patch, GridEvaluationEqualsPointEvaluation) {
  const Patch patches[] = {test::sphere(2.0), test::torus(3.0, 1.0), test::saddle()};
  for (const Patch& patch : patches) {
    std::vector<double> us, vs;
    for (int i = 0; i <= 12; ++i) us.push_back(patch.u0 + (patch.u1 - patch.u0) * i / 12.0);
    for (int j = 0; j <= 9; ++j) vs.push_back(patch.v0 + (patch.v1 - patch.v0) * j / 9.0);
    std::vector<SurfaceDerivatives> grid(us.size() * vs.size());
    evaluate_grid(patch, us, vs, grid);
    for (std::size_t i = 0; i < us.size(); ++i)
      for (std::size_t j = 0; j < vs.size(); ++j) {
        const SurfaceDerivatives a = evaluate(patch, us[i], vs[j]);
        const SurfaceDerivatives& b = grid[i * vs.size() + j];
        for (auto [x, y] : {std::pair{a.p, b.p}, {a.pu, b.pu}, {a.pv, b.pv}, {a.puu, b.puu}, {a.puv, b.puv},
                            {a.pvv, b.pvv}})
          EXPECT_LT(glm::length(x - y), 1e-11 * (1 + glm::length(x)));
      }
  }
}

TEST(Patch, RationalSphereIsExact) {
  const Patch s = test::sphere(2.5);
  for (int i = 0; i <= 40; ++i)
    for (int j = 0; j <= 40; ++j) EXPECT_NEAR(glm::length(evaluate(s, i / 40.0, j / 40.0).p), 2.5, 1e-13);
}

TEST(Patch, InvalidInputsAreRejected) {
  const glm::dvec3 pts[4] = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {1, 1, 0}};
  using test::error_code;
  EXPECT_EQ(error_code(make_bezier_patch(0, 1, std::span(pts, 2))), ErrorCode::invalid_argument); // degree 0
  EXPECT_EQ(error_code(make_bezier_patch(1, 1, std::span(pts, 3))), ErrorCode::invalid_argument); // 3 of 4 points
  const double bad_w[4] = {1, -1, 1, 1};
  EXPECT_EQ(error_code(make_bezier_patch(1, 1, pts, bad_w)), ErrorCode::invalid_argument); // negative weight
  const glm::dvec3 nan_pts[4] = {{0, 0, 0}, {NAN, 0, 0}, {0, 1, 0}, {1, 1, 0}};
  Result<Patch> r = make_bezier_patch(1, 1, nan_pts);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().code, ErrorCode::non_finite);
  // Decreasing knots, wrong knot count, multiplicity above degree + 1.
  EXPECT_EQ(error_code(make_bspline_patch(1, 1, 2, 2, {0, 1, 0, 1}, {0, 0, 1, 1}, pts)), ErrorCode::invalid_argument);
  EXPECT_EQ(error_code(make_bspline_patch(1, 1, 2, 2, {0, 0, 1}, {0, 0, 1, 1}, pts)), ErrorCode::invalid_argument);
  EXPECT_EQ(error_code(make_bspline_patch(1, 1, 2, 2, {0, 0, 0, 1}, {0, 0, 1, 1}, pts)), ErrorCode::invalid_argument);
}

} // namespace
} // namespace dp

// Principal curvatures and directions against closed forms on exact surfaces.
// Sign convention: k > 0 when the surface bends toward +normal, so convex
// surfaces with outward normals have negative curvatures.
#include "analytic_surfaces.hpp"

#include <dp/geometry.hpp>

#include <glm/geometric.hpp>

#include <cmath>

namespace dp {
namespace {

constexpr double k_rel = 1e-9;

void expect_frame_orthonormal(const SurfaceFrame& f) {
  EXPECT_NEAR(glm::length(f.normal), 1.0, 1e-12);
  EXPECT_NEAR(glm::length(f.dir_u), 1.0, 1e-12);
  EXPECT_NEAR(glm::length(f.dir_v), 1.0, 1e-12);
  EXPECT_NEAR(glm::dot(f.normal, f.dir_u), 0.0, 1e-12);
  EXPECT_NEAR(glm::dot(f.normal, f.dir_v), 0.0, 1e-12);
  EXPECT_NEAR(glm::dot(f.dir_u, f.dir_v), 0.0, 1e-12);
  EXPECT_LT(glm::length(glm::cross(f.dir_u, f.dir_v) - f.normal), 1e-12) << "frame must be right-handed";
  EXPECT_GE(std::fabs(f.k_u), std::fabs(f.k_v));
}

SurfaceFrame frame_at(const Patch& p, double u, double v) {
  Result<SurfaceFrame> f = surface_frame(p, u, v);
  EXPECT_TRUE(f.ok()) << (f.ok() ? "" : f.error().describe());
  return f.ok() ? f.value() : SurfaceFrame{};
}

TEST(Curvature, SphereIsUmbilicWithNegativeCurvature) {
  for (double r : {0.01, 1.0, 7.5, 1000.0}) {
    const Patch s = test::sphere(r);
    for (double u : {0.03, 0.2, 0.41, 0.77})
      for (double v : {0.1, 0.35, 0.5, 0.62, 0.9}) {
        const SurfaceFrame f = frame_at(s, u, v);
        EXPECT_NEAR(f.k_u, -1.0 / r, k_rel / r);
        EXPECT_NEAR(f.k_v, -1.0 / r, k_rel / r);
        // Outward normal: along the position vector.
        EXPECT_NEAR(glm::dot(f.normal, glm::normalize(f.position)), 1.0, 1e-12);
        expect_frame_orthonormal(f);
      }
  }
}

TEST(Curvature, SpherePolesHaveTheLimitNormal) {
  const Patch s = test::sphere(2.0);
  for (double u : {0.0, 0.3, 0.8}) {
    const SurfaceFrame south = frame_at(s, u, 0.0);
    const SurfaceFrame north = frame_at(s, u, 1.0);
    EXPECT_TRUE(south.singular);
    EXPECT_TRUE(north.singular);
    EXPECT_LT(glm::length(south.normal - glm::dvec3(0, 0, -1)), 1e-12);
    EXPECT_LT(glm::length(north.normal - glm::dvec3(0, 0, 1)), 1e-12);
    EXPECT_NEAR(north.k_u, -0.5, 1e-6);
    EXPECT_NEAR(north.k_v, -0.5, 1e-6);
    EXPECT_NEAR(south.k_u, -0.5, 1e-6);
    EXPECT_NEAR(south.k_v, -0.5, 1e-6);
    expect_frame_orthonormal(north);
    expect_frame_orthonormal(south);
  }
}

TEST(Curvature, CylinderHasOneZeroCurvatureAlongTheAxis) {
  const double r = 1.7;
  const Patch c = test::cylinder(r, 4.0);
  for (double u : {0.05, 0.3, 0.66})
    for (double v : {0.0, 0.25, 0.5, 1.0}) {
      const SurfaceFrame f = frame_at(c, u, v);
      EXPECT_NEAR(f.k_u, -1.0 / r, k_rel / r);
      EXPECT_NEAR(f.k_v, 0.0, k_rel / r);
      // The curved direction is horizontal, the straight one is the axis.
      EXPECT_NEAR(std::fabs(f.dir_v.z), 1.0, 1e-9);
      EXPECT_NEAR(f.dir_u.z, 0.0, 1e-9);
      expect_frame_orthonormal(f);
    }
}

TEST(Curvature, TorusEquators) {
  const double R = 3.0, r = 1.0;
  const Patch t = test::torus(R, r);
  for (double u : {0.0, 0.1, 0.37, 0.5, 0.9}) {
    // Outer equator: both negative (convex), tube curvature the larger.
    const SurfaceFrame outer = frame_at(t, u, 0.0);
    EXPECT_NEAR(glm::length(outer.position), R + r, 1e-12);
    EXPECT_NEAR(outer.k_u, -1.0 / r, k_rel);
    EXPECT_NEAR(outer.k_v, -1.0 / (R + r), k_rel);
    EXPECT_NEAR(std::fabs(outer.dir_u.z), 1.0, 1e-9); // tube direction is vertical at the equator
    expect_frame_orthonormal(outer);
    // Inner equator: saddle; the horizontal circle bends toward the (inward-to-axis) normal.
    const SurfaceFrame inner = frame_at(t, u, 0.5);
    EXPECT_NEAR(glm::length(inner.position), R - r, 1e-12);
    EXPECT_NEAR(inner.k_u, -1.0 / r, k_rel);
    EXPECT_NEAR(inner.k_v, 1.0 / (R - r), k_rel);
    EXPECT_NEAR(std::fabs(inner.dir_u.z), 1.0, 1e-9);
    EXPECT_NEAR(inner.dir_v.z, 0.0, 1e-9);
    expect_frame_orthonormal(inner);
  }
}

TEST(Curvature, SaddleAtOrigin) {
  const Patch s = test::saddle();
  const SurfaceFrame f = frame_at(s, 0.5, 0.5);
  EXPECT_LT(glm::length(f.position), 1e-15);
  EXPECT_LT(glm::length(f.normal - glm::dvec3(0, 0, 1)), 1e-15);
  // |k_u| == |k_v| == 1: which one is k_u is a tie; the values are +1 and -1.
  EXPECT_NEAR(std::fabs(f.k_u), 1.0, k_rel);
  EXPECT_NEAR(f.k_u + f.k_v, 0.0, k_rel);
  // The +1 direction is the diagonal x = y, the -1 direction x = -y.
  const glm::dvec3 plus = f.k_u > 0 ? f.dir_u : f.dir_v;
  const glm::dvec3 minus = f.k_u > 0 ? f.dir_v : f.dir_u;
  EXPECT_NEAR(std::fabs(glm::dot(plus, glm::normalize(glm::dvec3(1, 1, 0)))), 1.0, 1e-12);
  EXPECT_NEAR(std::fabs(glm::dot(minus, glm::normalize(glm::dvec3(1, -1, 0)))), 1.0, 1e-12);
  expect_frame_orthonormal(f);
}

TEST(Curvature, FlatPatchHasZeroCurvatureAndAStableFrame) {
  const Patch p = test::plane();
  for (double u : {0.0, 0.2, 0.5, 1.0})
    for (double v : {0.0, 0.45, 1.0}) {
      const SurfaceFrame f = frame_at(p, u, v);
      EXPECT_EQ(f.k_u, 0.0);
      EXPECT_EQ(f.k_v, 0.0);
      EXPECT_LT(glm::length(f.normal - glm::dvec3(0, 0, 1)), 1e-14);
      // Deterministic frame at an umbilic: along the longer partial.
      const SurfaceDerivatives d = evaluate(p, u, v);
      const glm::dvec3 longer = glm::dot(d.pu, d.pu) >= glm::dot(d.pv, d.pv) ? d.pu : d.pv;
      EXPECT_NEAR(glm::dot(f.dir_u, glm::normalize(longer)), 1.0, 1e-12);
      expect_frame_orthonormal(f);
    }
}

TEST(Curvature, OrientationFlipsNormalAndCurvatureSigns) {
  const Patch s = test::sphere(2.0);
  const SurfaceFrame out = surface_frame(s, 0.3, 0.4, 1).value();
  const SurfaceFrame in = surface_frame(s, 0.3, 0.4, -1).value();
  EXPECT_LT(glm::length(out.normal + in.normal), 1e-15);
  EXPECT_NEAR(in.k_u, 0.5, k_rel);
  EXPECT_NEAR(in.k_v, 0.5, k_rel);
  expect_frame_orthonormal(in);
}

TEST(Curvature, HalfWidths) {
  const double eps = 0.1, delta = 0.5;
  const double a = std::sqrt(2 * eps - eps * eps);
  EXPECT_FLOAT_EQ(half_width(0.0f, eps, delta), 0.5f);
  EXPECT_FLOAT_EQ(half_width(-4.0f, eps, delta), float(a / 4.0));
  EXPECT_FLOAT_EQ(half_width(4.0f, eps, delta), float(a / 4.0));
  EXPECT_FLOAT_EQ(half_width(1e-30f, eps, delta), 0.5f);
  EXPECT_FLOAT_EQ(half_width(1e30f, eps, delta), float(a / 1e30)); // finite, and the formula's value
  // Hand values: eps 0.02 gives a = sqrt(0.0396) = 0.198997487...; eps 1 gives a = 1.
  EXPECT_FLOAT_EQ(half_width(1.0f, 0.02, 0.1), 0.1f); // a / |k| = 0.199 > delta
  EXPECT_FLOAT_EQ(half_width(10.0f, 0.02, 0.1), 0.0198997487f);
  EXPECT_FLOAT_EQ(half_width(2.0f, 1.0, 5.0), 0.5f);
}

} // namespace
} // namespace dp

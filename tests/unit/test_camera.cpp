#include <dp/camera.hpp>

#include <glm/geometric.hpp>
#include <glm/trigonometric.hpp>

#include <gtest/gtest.h>

#include <cstdio>

namespace dp {
namespace {

TEST(Camera, FrustumKeepsWhatIsInFrontAndCullsWhatIsBehind) {
  Camera c;
  c.eye = {0, -10, 0};
  c.target = {0, 0, 0};
  const Frustum f = make_frustum(c);
  EXPECT_FALSE(box_outside_frustum(f, {-1, -1, -1}, {1, 1, 1}));
  EXPECT_TRUE(box_outside_frustum(f, {-1, -20, -1}, {1, -15, 1}));   // behind the eye
  EXPECT_TRUE(box_outside_frustum(f, {50, -1, -1}, {52, 1, 1}));      // far to the right
  EXPECT_TRUE(box_outside_frustum(f, {-1, 200, -1}, {1, 201, 1}));    // beyond z_far
  EXPECT_FALSE(box_outside_frustum(f, {-100, -1, -1}, {100, 1, 1}));  // straddles
}

TEST(Camera, NormalConeBackFacing) {
  const glm::dvec3 lo(-1, -1, -1), hi(1, 1, 1), eye(0, -20, 0);
  // Normals pointing +y (away from an eye at -y) within 10 degrees: culled.
  EXPECT_TRUE(cone_faces_away(lo, hi, {0, 1, 0}, std::cos(glm::radians(10.0)), eye));
  // Facing the eye: kept.
  EXPECT_FALSE(cone_faces_away(lo, hi, {0, -1, 0}, std::cos(glm::radians(10.0)), eye));
  // Sideways normals: some may be seen at the box's edge: kept.
  EXPECT_FALSE(cone_faces_away(lo, hi, {1, 0, 0}, std::cos(glm::radians(10.0)), eye));
  // A wide cone is never culled, nor is anything when the eye is inside.
  EXPECT_FALSE(cone_faces_away(lo, hi, {0, 1, 0}, -1.0, eye));
  EXPECT_FALSE(cone_faces_away(lo, hi, {0, 1, 0}, 0.99, {0, 0, 0}));
  // Brute force: when culled, no normal in the cone (axis and rim) faces any box corner-to-eye direction.
  // The axes sweep a full turn, so both outcomes must occur: counted, so a
  // cone_faces_away that never culled (or always did) fails here.
  int culled = 0, kept = 0;
  for (int trial = 0; trial < 200; ++trial) {
    const double a = trial * 0.0314;
    const glm::dvec3 axis(std::sin(a) * std::cos(3 * a), std::cos(a), std::sin(2 * a) * 0.3);
    const double cc = std::cos(glm::radians(5.0 + trial % 30));
    if (!cone_faces_away(lo, hi, axis, cc, eye)) {
      ++kept;
      continue;
    }
    ++culled;
    // The axis and 16 normals on the cone's rim (the extreme ones), against every corner.
    const glm::dvec3 n = glm::normalize(axis);
    const glm::dvec3 e1 = glm::normalize(glm::cross(n, std::fabs(n.x) < 0.9 ? glm::dvec3(1, 0, 0) : glm::dvec3(0, 1, 0)));
    const glm::dvec3 e2 = glm::cross(n, e1);
    const double sin_theta = std::sqrt(1.0 - cc * cc);
    for (int r = -1; r < 16; ++r) {
      const double t = r * (2.0 * M_PI / 16.0);
      const glm::dvec3 normal = r < 0 ? n : cc * n + sin_theta * (std::cos(t) * e1 + std::sin(t) * e2);
      for (int k = 0; k < 8; ++k) {
        const glm::dvec3 corner(k & 1 ? hi.x : lo.x, k & 2 ? hi.y : lo.y, k & 4 ? hi.z : lo.z);
        EXPECT_LT(glm::dot(normal, eye - corner), 0.0) << "trial " << trial << ", rim normal " << r;
      }
    }
  }
  // Measured: 89 culled, 111 kept (deterministic). Bound: at least 50 of each (a quarter of the trials).
  EXPECT_GE(culled, 50);
  EXPECT_GE(kept, 50);
  std::printf("cone trials: %d culled, %d kept\n", culled, kept);
}

TEST(Camera, CanonicalViewsFrameTheBox) {
  const glm::dvec3 lo(-3, -2, 0), hi(3.4, 2, 3.15);
  for (const char* name : {"front", "back", "left", "right", "top", "bottom", "three-quarter"}) {
    Camera c;
    ASSERT_TRUE(camera_for_view(name, lo, hi, 4.0 / 3.0, c)) << name;
    const Frustum f = make_frustum(c);
    EXPECT_FALSE(box_outside_frustum(f, lo, hi)) << name;
    const double r = projected_radius_pixels(c, lo, hi, 600);
    EXPECT_GT(r, 150) << name;
    EXPECT_LT(r, 300) << name;
  }
  Camera c;
  EXPECT_FALSE(camera_for_view("sideways", lo, hi, 1.0, c));
}

} // namespace
} // namespace dp

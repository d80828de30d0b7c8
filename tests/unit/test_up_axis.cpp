// camera_for_view() on a model's up axis: each named view keeps its meaning
// (front from the front, top from above, up pointing up) whichever axis is up.
#include <dp/camera.hpp>

#include <glm/geometric.hpp>

#include <gtest/gtest.h>

namespace dp {
namespace {

glm::dvec3 view_direction(std::string_view name, UpAxis up) {
  Camera c;
  EXPECT_TRUE(camera_for_view(name, glm::dvec3(-1.0), glm::dvec3(1.0), 1.0, c, up)) << name;
  return glm::normalize(c.eye - c.target);
}

glm::dvec3 view_up(std::string_view name, UpAxis up) {
  Camera c;
  EXPECT_TRUE(camera_for_view(name, glm::dvec3(-1.0), glm::dvec3(1.0), 1.0, c, up)) << name;
  return c.up;
}

void expect_near(const glm::dvec3& a, const glm::dvec3& b) {
  EXPECT_NEAR(glm::length(a - b), 0.0, 1e-12) << a.x << "," << a.y << "," << a.z << " vs " << b.x << "," << b.y << "," << b.z;
}

TEST(UpAxis, Parses) {
  EXPECT_EQ(parse_up_axis("x"), UpAxis::x);
  EXPECT_EQ(parse_up_axis("y"), UpAxis::y);
  EXPECT_EQ(parse_up_axis("z"), UpAxis::z);
  EXPECT_FALSE(parse_up_axis("w"));
  EXPECT_FALSE(parse_up_axis("0,1,0"));
}

TEST(UpAxis, ZUpIsTheDefault) {
  for (std::string_view name : {"front", "back", "left", "right", "top", "bottom", "three-quarter"}) {
    Camera a, b;
    ASSERT_TRUE(camera_for_view(name, glm::dvec3(-1.0), glm::dvec3(1.0), 1.0, a));
    ASSERT_TRUE(camera_for_view(name, glm::dvec3(-1.0), glm::dvec3(1.0), 1.0, b, UpAxis::z));
    EXPECT_EQ(a.eye, b.eye) << name;
    EXPECT_EQ(a.up, b.up) << name;
  }
  expect_near(view_up("front", UpAxis::z), {0, 0, 1});
  expect_near(view_direction("top", UpAxis::z), {0, 0, 1});
}

TEST(UpAxis, YUpSeesTheFrontFromPlusZAndTheTopFromPlusY) {
  expect_near(view_direction("front", UpAxis::y), {0, 0, 1});
  expect_near(view_up("front", UpAxis::y), {0, 1, 0});
  expect_near(view_direction("right", UpAxis::y), {1, 0, 0});
  expect_near(view_direction("top", UpAxis::y), {0, 1, 0});
  expect_near(view_direction("bottom", UpAxis::y), {0, -1, 0});
  // The three-quarter view looks from above: its eye is on the +y side.
  EXPECT_GT(view_direction("three-quarter", UpAxis::y).y, 0.3);
  EXPECT_GT(glm::dot(view_up("three-quarter", UpAxis::y), glm::dvec3(0, 1, 0)), 0.99);
}

TEST(UpAxis, XUpLooksDownFromPlusX) {
  expect_near(view_direction("top", UpAxis::x), {1, 0, 0});
  expect_near(view_up("front", UpAxis::x), {1, 0, 0});
  EXPECT_GT(view_direction("three-quarter", UpAxis::x).x, 0.3);
}

} // namespace
} // namespace dp

// A mesh input as its own reference surface: its triangles, interpolated
// outward normals, positions relative to the origin; a cloud refused.
#include "mesh_fixtures.hpp"

#include <dp/render/reference_point_set.hpp>

#include <gtest/gtest.h>

namespace dp::test {
namespace {

TEST(ReferencePointSet, MeshTrianglesAndNormals) {
  const TruthSet ts = torus_mesh(20, 40, 0.2);
  const glm::dvec3 origin(0.5, 0, 0);
  const Result<render::ReferenceMesh> m = render::reference_from_mesh(ts.set, origin);
  ASSERT_TRUE(m.ok());
  ASSERT_EQ(m.value().vertices.size(), ts.set.positions.size());
  EXPECT_EQ(m.value().indices.size(), 3 * ts.set.triangles.size());
  double worst = 1;
  for (std::size_t i = 0; i < ts.truth.size(); ++i) {
    worst = std::min(worst, glm::dot(glm::dvec3(m.value().vertices[i].normal), ts.truth[i].normal));
    EXPECT_LT(glm::length(glm::dvec3(m.value().vertices[i].position) + origin - ts.set.positions[i]), 1e-6);
  }
  EXPECT_GT(worst, 0.95) << worst; // measured 0.994 (6.3 degrees at worst on this coarse mesh): the normals face outward
}

TEST(ReferencePointSet, CloudHasNone) {
  const TruthSet ts = torus_cloud(100, 0.0);
  EXPECT_EQ(render::reference_from_mesh(ts.set, glm::dvec3(0.0)).error().code, ErrorCode::invalid_argument);
}

} // namespace
} // namespace dp::test

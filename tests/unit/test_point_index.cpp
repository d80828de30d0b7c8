// The k-d tree index the estimator queries, against brute force: a set large
// enough to be split into parts (one tree each) must answer every query as
// one tree over the whole set would, at the parts' borders too.
#include "../../lib/mesh/src/point_index.hpp"

#include <gtest/gtest.h>
#include <glm/geometric.hpp>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

namespace {

using dp::mesh_detail::Neighbour;
using dp::mesh_detail::PointIndex;

// Points on a sphere, with exact duplicates and a flat disc (many equal z,
// so the median splits meet ties).
std::vector<glm::dvec3> awkward_set(std::size_t n) {
  std::mt19937 rng(7);
  std::normal_distribution<double> g;
  std::uniform_real_distribution<double> u(-1, 1);
  std::vector<glm::dvec3> p;
  while (p.size() < n) {
    const std::size_t k = p.size();
    if (k % 10 == 3 && k > 0) p.push_back(p[k - 1]);                      // duplicate
    else if (k % 10 == 5) p.push_back(glm::dvec3(u(rng), u(rng), 0.0));   // on the plane z = 0
    else p.push_back(glm::normalize(glm::dvec3(g(rng), g(rng), g(rng))));
  }
  return p;
}

std::vector<std::uint32_t> brute_within(const std::vector<glm::dvec3>& p, const glm::dvec3& q, double r) {
  std::vector<std::uint32_t> out;
  for (std::size_t i = 0; i < p.size(); ++i) {
    const glm::dvec3 d = p[i] - q;
    if (glm::dot(d, d) < r * r) out.push_back(std::uint32_t(i));
  }
  return out;
}

std::vector<double> brute_nearest(const std::vector<glm::dvec3>& p, const glm::dvec3& q, std::size_t k) {
  std::vector<double> d2;
  for (const glm::dvec3& v : p) d2.push_back(glm::dot(v - q, v - q));
  std::sort(d2.begin(), d2.end());
  d2.resize(std::min(k, d2.size()));
  return d2;
}

void expect_same_answers(const std::vector<glm::dvec3>& points, const std::vector<glm::dvec3>& queries) {
  const PointIndex index(points);
  std::vector<Neighbour> nb;
  for (const glm::dvec3& q : queries) {
    for (double r : {0.02, 0.1, 0.5}) {
      index.within(q, r, nb);
      std::vector<std::uint32_t> got;
      for (const Neighbour& n : nb) {
        got.push_back(n.index);
        EXPECT_DOUBLE_EQ(n.distance2, glm::dot(points[n.index] - q, points[n.index] - q));
      }
      std::sort(got.begin(), got.end());
      ASSERT_EQ(got, brute_within(points, q, r)) << "within " << r;
    }
    for (std::size_t k : {1u, 9u, 64u}) {
      index.nearest(q, k, nb);
      std::vector<double> got;
      std::vector<std::uint32_t> ids;
      for (const Neighbour& n : nb) got.push_back(n.distance2), ids.push_back(n.index);
      ASSERT_EQ(got, brute_nearest(points, q, k)) << "nearest " << k;
      std::sort(ids.begin(), ids.end());
      EXPECT_TRUE(std::adjacent_find(ids.begin(), ids.end()) == ids.end()) << "a point returned twice";
    }
  }
}

TEST(PointIndex, PartsAnswerAsOneTree) {
  // 40,000 points: 8 parts (4,096 or more each); queries at data points (the
  // parts' medians among them), between them and off the surface.
  const std::vector<glm::dvec3> points = awkward_set(40000);
  std::vector<glm::dvec3> queries;
  for (std::size_t i = 0; i < points.size(); i += 397) queries.push_back(points[i]);
  queries.push_back(glm::dvec3(0.0));
  queries.push_back(glm::dvec3(0.0, 0.0, 1e-12));
  queries.push_back(glm::dvec3(3.0, -2.0, 0.5));
  expect_same_answers(points, queries);
}

TEST(PointIndex, SmallSetsAndLargeK) {
  const std::vector<glm::dvec3> points = awkward_set(37);
  const PointIndex index(points);
  std::vector<Neighbour> nb;
  index.nearest(glm::dvec3(0.1, 0.2, 0.3), 100, nb);
  EXPECT_EQ(nb.size(), points.size());
  expect_same_answers(points, {points[0], glm::dvec3(0.5)});
}

} // namespace

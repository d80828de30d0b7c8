// A k-d tree over points (nanoflann), for radius and k-nearest queries.
// Queries are const and safe from several threads at once.
#pragma once

#include <glm/vec3.hpp>

#include <cstdint>
#include <memory>
#include <vector>

namespace dp::mesh_detail {

struct Neighbour {
  std::uint32_t index;
  double distance2; // squared distance, model units^2
};

// The point indices in Morton (Z-curve) order of a 1024^3 grid over their
// bounds: queries made in this order touch the tree and the points a
// neighbour's query just touched, so they hit the cache (the estimator's
// k-d tree searches run about twice as fast on a shuffled cloud).
std::vector<std::uint32_t> locality_order(const std::vector<glm::dvec3>& points);

class PointIndex {
public:
  explicit PointIndex(const std::vector<glm::dvec3>& points);
  ~PointIndex();
  PointIndex(const PointIndex&) = delete;
  PointIndex& operator=(const PointIndex&) = delete;

  // Every point within radius of p (the query point itself included), in no order.
  void within(const glm::dvec3& p, double radius, std::vector<Neighbour>& out) const;
  // The k nearest points to p (fewer if the set is smaller), sorted by distance.
  void nearest(const glm::dvec3& p, std::size_t k, std::vector<Neighbour>& out) const;

private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

} // namespace dp::mesh_detail

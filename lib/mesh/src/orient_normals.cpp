// Normal orientation by propagation over a minimum spanning tree (Hoppe et al. 1992).
#include "initial_normals.hpp"

#include <glm/geometric.hpp>

#include <algorithm>
#include <queue>

namespace dp::mesh_detail {
namespace {

struct Edge {
  double cost;
  std::uint32_t from, to;
  bool operator>(const Edge& o) const { return cost > o.cost; }
};

constexpr std::size_t k_graph_neighbours = 10;

// Grows the tree from seed, turning each reached normal to agree with its parent.
void grow(const std::vector<glm::dvec3>& points, const PointIndex& index, std::vector<glm::dvec3>& normals,
          std::vector<char>& reached, std::uint32_t seed) {
  std::priority_queue<Edge, std::vector<Edge>, std::greater<>> heap;
  std::vector<Neighbour> nb;
  heap.push({0.0, seed, seed});
  while (!heap.empty()) {
    const Edge e = heap.top();
    heap.pop();
    if (reached[e.to]) continue;
    reached[e.to] = 1;
    if (e.from != e.to && glm::dot(normals[e.from], normals[e.to]) < 0) normals[e.to] = -normals[e.to];
    index.nearest(points[e.to], k_graph_neighbours, nb);
    for (const Neighbour& n : nb)
      if (!reached[n.index] && glm::length(normals[n.index]) > 0)
        heap.push({1.0 - std::fabs(glm::dot(normals[e.to], normals[n.index])), e.to, n.index});
  }
}

} // namespace

void orient_by_propagation(const std::vector<glm::dvec3>& points, const PointIndex& index, std::vector<glm::dvec3>& normals) {
  std::vector<char> reached(points.size(), 0);
  for (std::size_t i = 0; i < points.size(); ++i)
    if (glm::length(normals[i]) == 0) reached[i] = 1;
  std::vector<std::uint32_t> order(points.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = static_cast<std::uint32_t>(i);
  std::sort(order.begin(), order.end(), [&](std::uint32_t a, std::uint32_t b) { return points[a].z > points[b].z; });
  for (std::uint32_t seed : order) {
    if (reached[seed]) continue;
    if (normals[seed].z < 0) normals[seed] = -normals[seed];
    grow(points, index, normals, reached, seed);
  }
}

} // namespace dp::mesh_detail

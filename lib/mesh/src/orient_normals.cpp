// Normal orientation by propagation over a minimum spanning tree (Hoppe et al.
// 1992): the k-nearest graph is built on every thread, the tree grown on one.
#include "initial_normals.hpp"
#include "parallel_for.hpp"

#include <glm/geometric.hpp>

#include <algorithm>
#include <numeric>
#include <queue>

namespace dp::mesh_detail {
namespace {

struct Edge {
  double cost;
  std::uint32_t from, to;
  bool operator>(const Edge& o) const { return cost > o.cost || (cost == o.cost && to > o.to); }
};

// Row i: the k_orientation_neighbours nearest other points of i (fewer for a small set; UINT32_MAX pads).
std::vector<std::uint32_t> neighbour_graph(const std::vector<glm::dvec3>& points, const PointIndex& index, int threads,
                                           const std::vector<std::uint32_t>& order) {
  constexpr std::size_t k = k_orientation_neighbours;
  std::vector<std::uint32_t> graph(points.size() * k, UINT32_MAX);
  parallel_for(points.size(), threads, [&](std::size_t j) {
    const std::size_t i = order[j];
    thread_local std::vector<Neighbour> nb;
    index.nearest(points[i], k + 1, nb);
    std::size_t n = 0;
    for (const Neighbour& q : nb)
      if (q.index != i && n < k) graph[i * k + n++] = q.index;
  });
  return graph;
}

// Grows the tree from seed, turning each reached normal to agree with its parent.
void grow(const std::vector<std::uint32_t>& graph, std::vector<glm::dvec3>& normals, std::vector<char>& reached,
          std::uint32_t seed) {
  constexpr std::size_t k = k_orientation_neighbours;
  std::priority_queue<Edge, std::vector<Edge>, std::greater<>> heap;
  heap.push({0.0, seed, seed});
  while (!heap.empty()) {
    const Edge e = heap.top();
    heap.pop();
    if (reached[e.to]) continue;
    reached[e.to] = 1;
    if (e.from != e.to && glm::dot(normals[e.from], normals[e.to]) < 0) normals[e.to] = -normals[e.to];
    for (std::size_t j = 0; j < k; ++j) {
      const std::uint32_t n = graph[std::size_t(e.to) * k + j];
      if (n != UINT32_MAX && !reached[n])
        heap.push({1.0 - std::fabs(glm::dot(normals[e.to], normals[n])), e.to, n});
    }
  }
}

} // namespace

void orient_by_propagation(const std::vector<glm::dvec3>& points, const PointIndex& index, std::vector<glm::dvec3>& normals,
                           int threads, const std::vector<std::uint32_t>& order) {
  const std::vector<std::uint32_t> graph = neighbour_graph(points, index, threads, order);
  std::vector<char> reached(points.size(), 0);
  for (std::size_t i = 0; i < points.size(); ++i)
    if (glm::length(normals[i]) == 0) reached[i] = 1;
  std::vector<std::uint32_t> seeds(points.size());
  std::iota(seeds.begin(), seeds.end(), 0u);
  std::sort(seeds.begin(), seeds.end(), [&](std::uint32_t a, std::uint32_t b) {
    return points[a].z > points[b].z || (points[a].z == points[b].z && a < b);
  });
  for (std::uint32_t seed : seeds) {
    if (reached[seed]) continue;
    if (normals[seed].z < 0) normals[seed] = -normals[seed];
    grow(graph, normals, reached, seed);
  }
}

} // namespace dp::mesh_detail

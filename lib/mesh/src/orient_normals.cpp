// Normal orientation by propagation over a (near) minimum spanning tree (Hoppe et al.
// 1992): the graph's rows come from the fits' neighbourhoods (nearest_row), the
// tree is grown on one thread.
#include "initial_normals.hpp"

#include <glm/geometric.hpp>

#include <algorithm>

namespace dp::mesh_detail {
namespace {

struct Edge {
  std::uint32_t from, to;
};

// Prim's frontier with costs in [0, 1] quantised into k_buckets buckets, each
// a stack: push is O(1) and pop scans up from the lowest non-empty bucket
// (on a smooth surface nearly every cost falls in the first few). A binary
// heap of the exact costs took a seventh of a clean cloud's estimate, on one
// thread; a tree minimal to 1 / k_buckets of cost orients as well.
class BucketQueue {
public:
  static constexpr std::size_t k_buckets = 1024;
  bool empty() const { return count_ == 0; }
  void push(double cost, Edge e) {
    const auto b = static_cast<std::size_t>(std::clamp(cost, 0.0, 1.0) * double(k_buckets - 1));
    buckets_[b].push_back(e);
    lowest_ = std::min(lowest_, b);
    ++count_;
  }
  Edge pop() { // not empty()
    while (buckets_[lowest_].empty()) ++lowest_;
    const Edge e = buckets_[lowest_].back();
    buckets_[lowest_].pop_back();
    --count_;
    return e;
  }

private:
  std::vector<std::vector<Edge>> buckets_ = std::vector<std::vector<Edge>>(k_buckets);
  std::size_t lowest_ = 0, count_ = 0;
};

// Grows the tree from seed, turning each reached normal to agree with its parent.
void grow(const std::vector<std::uint32_t>& graph, std::vector<glm::dvec3>& normals, std::vector<char>& reached,
          std::uint32_t seed, BucketQueue& frontier) {
  constexpr std::size_t k = k_orientation_neighbours;
  frontier.push(0.0, {seed, seed});
  while (!frontier.empty()) {
    const Edge e = frontier.pop();
    if (reached[e.to]) continue;
    reached[e.to] = 1;
    if (e.from != e.to && glm::dot(normals[e.from], normals[e.to]) < 0) normals[e.to] = -normals[e.to];
    for (std::size_t j = 0; j < k; ++j) {
      const std::uint32_t n = graph[std::size_t(e.to) * k + j];
      if (n != UINT32_MAX && !reached[n]) frontier.push(1.0 - std::fabs(glm::dot(normals[e.to], normals[n])), {e.to, n});
    }
  }
}

} // namespace

void nearest_row(const std::vector<Neighbour>& neighbours, std::uint32_t self, std::uint32_t* row) {
  // The k best so far, kept sorted by insertion: a neighbourhood holds a few
  // dozen points, and copying them for a partial sort cost 8% of a clean
  // cloud's estimate.
  constexpr std::size_t k = k_orientation_neighbours;
  const auto closer = [](const Neighbour& a, const Neighbour& b) {
    return a.distance2 < b.distance2 || (a.distance2 == b.distance2 && a.index < b.index);
  };
  Neighbour best[k];
  std::size_t m = 0;
  for (const Neighbour& q : neighbours) {
    if (q.index == self || (m == k && !closer(q, best[k - 1]))) continue;
    std::size_t j = m < k ? m++ : k - 1;
    for (; j > 0 && closer(q, best[j - 1]); --j) best[j] = best[j - 1];
    best[j] = q;
  }
  for (std::size_t j = 0; j < k; ++j) row[j] = j < m ? best[j].index : UINT32_MAX;
}

void orient_by_propagation(const std::vector<glm::dvec3>& points, const std::vector<std::uint32_t>& graph,
                           std::vector<glm::dvec3>& normals) {
  std::vector<char> reached(points.size(), 0);
  for (std::size_t i = 0; i < points.size(); ++i)
    if (glm::length(normals[i]) == 0) reached[i] = 1;
  // Topmost first (ties by index), sorted by value rather than through the points.
  std::vector<std::pair<double, std::uint32_t>> seeds(points.size());
  for (std::size_t i = 0; i < points.size(); ++i) seeds[i] = {-points[i].z, std::uint32_t(i)};
  std::sort(seeds.begin(), seeds.end());
  BucketQueue frontier;
  for (const auto& [height, seed] : seeds) {
    if (reached[seed]) continue;
    if (normals[seed].z < 0) normals[seed] = -normals[seed];
    grow(graph, normals, reached, seed, frontier);
  }
}

} // namespace dp::mesh_detail

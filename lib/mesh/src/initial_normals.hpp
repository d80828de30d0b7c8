// The normals a fit starts from: the mesh's, the file's, or estimated by PCA
// and oriented by propagation over the nearest-neighbour graph.
#pragma once

#include "point_index.hpp"

#include <dp/point_set.hpp>

#include <vector>

namespace dp::mesh_detail {

// Area-weighted triangle normals summed at each vertex (following the
// winding); zero at a vertex no triangle with area touches.
std::vector<glm::dvec3> mesh_vertex_normals(const PointSet& mesh);

// The unit normal of the weighted covariance's least eigenvector over the
// neighbours of p (weights (1 - d^2/support^2)^2); zero when fewer than 3
// neighbours carry weight or the result is not finite. Sign arbitrary.
glm::dvec3 pca_normal(const std::vector<glm::dvec3>& points, const std::vector<Neighbour>& neighbours,
                      const glm::dvec3& p, double support);

// Neighbours per point in the orientation graph.
inline constexpr std::size_t k_orientation_neighbours = 10;

// Flips normals so that neighbours agree: a minimum spanning tree (to 1/1024
// of cost: Prim with a bucketed frontier) over the graph, row i
// (k_orientation_neighbours entries, UINT32_MAX pads) the nearest other points
// of i as nearest_row gives them, with cost 1 - |n_i . n_j|, grown on one
// thread from the point of largest z in each component (its normal turned to
// +z), each normal turned to agree with its tree parent's. Zero normals are
// left as they are. Deterministic.
void orient_by_propagation(const std::vector<glm::dvec3>& points, const std::vector<std::uint32_t>& graph,
                           std::vector<glm::dvec3>& normals);

// One graph row from a neighbourhood that holds at least the k + 1 nearest
// points of `self` (a radius query's, in any order): the k nearest other
// than self by distance then index, UINT32_MAX padding a short row. Reusing
// the fits' neighbourhoods this way saves a cloud a k-nearest query a point.
void nearest_row(const std::vector<Neighbour>& neighbours, std::uint32_t self, std::uint32_t* row);

} // namespace dp::mesh_detail

// The sampler's evaluator: a patch's n x n cell centres, k_lanes points at a
// time in structure-of-arrays form. The v basis is tabulated once per patch
// and the u basis contracted with the control net once per row, so a point
// costs one (degree_v + 1)-term sum per derivative and coordinate, in loops
// over the lanes with a constant trip count that the compiler vectorises.
// Every sum is the one evaluate_grid computes, in the same order, so the
// results equal evaluate_grid's (and evaluate's) bit for bit.
// Internal to dp::surface.
#pragma once

#include <dp/patch.hpp>

#include <cstddef>
#include <vector>

namespace dp::detail {

// Points evaluated together. A multiple of every vector width in use.
inline constexpr std::size_t k_lanes = 8;

// Position and partial derivatives of k_lanes points: p[c][l] is coordinate
// c (x, y, z) of lane l, model units (per unit parameter for derivatives).
struct DerivativeLanes {
  double p[3][k_lanes], pu[3][k_lanes], pv[3][k_lanes];
  double puu[3][k_lanes], puv[3][k_lanes], pvv[3][k_lanes];
};

// Lane l of a DerivativeLanes as one SurfaceDerivatives.
SurfaceDerivatives lane_derivatives(const DerivativeLanes& d, std::size_t l);

class CellGrid {
public:
  // The patch must pass validate_patch; n >= 1. The patch must outlive the grid.
  CellGrid(const Patch& patch, std::size_t n);

  // Cell centre parameters: u0 + (i + 0.5) (u1 - u0) / n (coverage.cpp uses the same).
  double u(std::size_t i) const { return us_[i]; }
  double v(std::size_t j) const { return vs_[j]; }
  // Column blocks of k_lanes per row: ceil(n / k_lanes).
  std::size_t blocks() const { return blocks_; }

  // Contracts row i's u basis with the control net; evaluate() reads it.
  void set_row(std::size_t i);
  // The derivatives at (u(i), v(j)) for the current row i, j = b * k_lanes + l;
  // lanes past column n - 1 repeat column n - 1.
  void evaluate(std::size_t b, DerivativeLanes& out) const;

private:
  const Patch& patch_;
  std::size_t blocks_ = 0, terms_ = 0; // terms_: degree_v + 1
  std::vector<double> us_, vs_;
  // Column basis, block b, derivative order d, term k, lane l at
  // ((b * 3 + d) * terms_ + k) * k_lanes + l.
  std::vector<double> col_basis_;
  std::vector<int> col_first_;     // first control column of lane (b * k_lanes + l)
  std::vector<char> same_span_;    // per block: every lane in one knot span
  // Current row: u-derivative order d, homogeneous coordinate c, control column k at (d * 4 + c) * count_v + k.
  std::vector<double> row_;
};

} // namespace dp::detail

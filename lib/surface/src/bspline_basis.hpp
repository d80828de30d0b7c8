// B-spline basis functions and their first two derivatives (Piegl & Tiller,
// The NURBS Book, algorithms A2.1 and A2.3), shared by the point and grid
// evaluators (patch.cpp) and the sampler's cell grid (cell_grid.cpp), so
// every path computes the same basis values bit for bit. Internal to dp::surface.
#pragma once

#include <vector>

namespace dp::detail {

inline constexpr int k_max_degree = 31;

// The span index s with knots[s] <= t < knots[s+1], restricted to the valid
// range [degree, count-1] so the domain end t == knots[count] maps to the last span.
// knots: count + degree + 1 non-decreasing values; t finite.
int find_span(int degree, int count, const std::vector<double>& knots, double t);

// Basis functions N_{s-p+k} and their first two derivatives at t.
// ders[d][k] for d = 0..2, k = 0..p. Derivatives above p are zero.
struct BasisDerivs {
  int span = 0;
  double ders[3][k_max_degree + 1] = {};
};

// Fills out with the basis at t of degree p (1..k_max_degree) on knots U in
// the given span (find_span's).
void basis_derivs(int p, const std::vector<double>& U, int span, double t, BasisDerivs& out);

} // namespace dp::detail

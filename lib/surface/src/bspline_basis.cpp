// B-spline basis functions and derivatives (Piegl & Tiller, The NURBS Book,
// algorithms A2.1 and A2.3).
#include "bspline_basis.hpp"

#include <algorithm>
#include <utility>

namespace dp::detail {

// The span index s with knots[s] <= t < knots[s+1], restricted to the valid
// range [degree, count-1] so the domain end t == knots[count] maps to the last span.
int find_span(int degree, int count, const std::vector<double>& knots, double t) {
  if (t >= knots[count]) {
    int s = count - 1;
    while (s > degree && knots[s] == knots[s + 1]) --s;
    return s;
  }
  if (t <= knots[degree]) {
    int s = degree;
    while (s < count - 1 && knots[s + 1] <= t) ++s;
    return s;
  }
  auto it = std::upper_bound(knots.begin() + degree, knots.begin() + count + 1, t);
  return int(it - knots.begin()) - 1;
}

void basis_derivs(int p, const std::vector<double>& U, int span, double t, BasisDerivs& out) {
  out.span = span;
  double ndu[k_max_degree + 1][k_max_degree + 1];
  double left[k_max_degree + 1], right[k_max_degree + 1];
  ndu[0][0] = 1.0;
  for (int j = 1; j <= p; ++j) {
    left[j] = t - U[span + 1 - j];
    right[j] = U[span + j] - t;
    double saved = 0.0;
    for (int r = 0; r < j; ++r) {
      ndu[j][r] = right[r + 1] + left[j - r];
      double temp = ndu[r][j - 1] / ndu[j][r];
      ndu[r][j] = saved + right[r + 1] * temp;
      saved = left[j - r] * temp;
    }
    ndu[j][j] = saved;
  }
  for (int j = 0; j <= p; ++j) out.ders[0][j] = ndu[j][p];
  const int n = std::min(2, p);
  for (int d = n + 1; d <= 2; ++d)
    for (int j = 0; j <= p; ++j) out.ders[d][j] = 0.0;
  double a[2][k_max_degree + 1];
  for (int r = 0; r <= p; ++r) {
    int s1 = 0, s2 = 1;
    a[0][0] = 1.0;
    for (int k = 1; k <= n; ++k) {
      double d = 0.0;
      int rk = r - k, pk = p - k;
      if (r >= k) {
        a[s2][0] = a[s1][0] / ndu[pk + 1][rk];
        d = a[s2][0] * ndu[rk][pk];
      }
      int j1 = (rk >= -1) ? 1 : -rk;
      int j2 = (r - 1 <= pk) ? k - 1 : p - r;
      for (int j = j1; j <= j2; ++j) {
        a[s2][j] = (a[s1][j] - a[s1][j - 1]) / ndu[pk + 1][rk + j];
        d += a[s2][j] * ndu[rk + j][pk];
      }
      if (r <= pk) {
        a[s2][k] = -a[s1][k - 1] / ndu[pk + 1][r];
        d += a[s2][k] * ndu[r][pk];
      }
      out.ders[k][r] = d;
      std::swap(s1, s2);
    }
  }
  double factor = p;
  for (int k = 1; k <= n; ++k) {
    for (int j = 0; j <= p; ++j) out.ders[k][j] *= factor;
    factor *= p - k;
  }
}

} // namespace dp::detail

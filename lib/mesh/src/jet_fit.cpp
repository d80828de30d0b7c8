// Weighted least-squares jet fit and its curvature tensor.
#include "jet_fit.hpp"

#include <Eigen/Dense>
#include <glm/geometric.hpp>

#include <cmath>

namespace dp::mesh_detail {
namespace {

int coefficient_count(int degree) { return degree == 3 ? 10 : 6; }

// The monomials 1, x, y, x^2, xy, y^2 [, x^3, x^2 y, x y^2, y^3].
void monomials(double x, double y, int degree, double* m) {
  m[0] = 1; m[1] = x; m[2] = y; m[3] = x * x; m[4] = x * y; m[5] = y * y;
  if (degree == 3) { m[6] = x * x * x; m[7] = x * x * y; m[8] = x * y * y; m[9] = y * y * y; }
}

// The frame of the height field with gradient (fx, fy) and Hessian (fxx, fxy, fyy)
// at the origin of the local frame (t1, t2, axis).
bool frame_from_jet(double fx, double fy, double fxx, double fxy, double fyy, const glm::dvec3& t1, const glm::dvec3& t2,
                    const glm::dvec3& axis, SurfaceFrame& frame) {
  const double w = std::sqrt(1 + fx * fx + fy * fy);
  const glm::dvec3 ru = t1 + fx * axis, rv = t2 + fy * axis;
  const glm::dvec3 n = glm::normalize(glm::cross(ru, rv));
  // Shape operator in an orthonormal basis: I = L L^T (Cholesky), S = L^-1 II L^-T,
  // symmetric, diagonalised in closed form.
  const double e = 1 + fx * fx, f = fx * fy, g = 1 + fy * fy;
  const double l11 = std::sqrt(e), l21 = f / l11, l22 = std::sqrt(g - l21 * l21);
  const double i11 = 1 / l11, i21 = -l21 / (l11 * l22), i22 = 1 / l22; // L^-1, lower triangular
  const double L = fxx / w, M = fxy / w, N = fyy / w;
  const double s11 = i11 * i11 * L;
  const double s12 = i11 * (i21 * L + i22 * M);
  const double s22 = i21 * i21 * L + 2 * i21 * i22 * M + i22 * i22 * N;
  const double mean = (s11 + s22) / 2, dev = std::hypot((s11 - s22) / 2, s12);
  const double theta = 0.5 * std::atan2(2 * s12, s11 - s22);
  const double k1 = mean + dev, k2 = mean - dev;
  const bool first = std::fabs(k1) >= std::fabs(k2);
  const double y0 = first ? std::cos(theta) : -std::sin(theta), y1 = first ? std::sin(theta) : std::cos(theta);
  // Parameter-space direction v = L^-T y.
  const double v0 = i11 * y0 + i21 * y1, v1 = i22 * y1;
  glm::dvec3 du = v0 * ru + v1 * rv;
  du -= glm::dot(du, n) * n;
  const double len = glm::length(du);
  if (!(len > 0) || !std::isfinite(k1) || !std::isfinite(k2) || !std::isfinite(len)) return false;
  frame.normal = n;
  frame.dir_u = du / len;
  frame.dir_v = glm::cross(n, frame.dir_u);
  frame.k_u = first ? k1 : k2;
  frame.k_v = first ? k2 : k1;
  return true;
}

// sqrt(sum w (z - f)^2 / sum w) in the scaled frame.
double weighted_residual(const std::vector<glm::dvec3>& points, const std::vector<Neighbour>& neighbours, const glm::dvec3& p,
                         const glm::dvec3& t1, const glm::dvec3& t2, const glm::dvec3& axis, double support, int degree,
                         const Eigen::VectorXd& c) {
  double m[10], sum = 0, total = 0;
  for (const Neighbour& nb : neighbours) {
    const double s = 1 - nb.distance2 / (support * support);
    if (!(s > 0)) continue;
    const glm::dvec3 d = (points[nb.index] - p) / support;
    monomials(glm::dot(d, t1), glm::dot(d, t2), degree, m);
    const double e = glm::dot(d, axis) - Eigen::Map<const Eigen::VectorXd>(m, c.size()).dot(c);
    sum += s * s * e * e;
    total += s * s;
  }
  return total > 0 ? std::sqrt(sum / total) : 0.0;
}

} // namespace

void tangent_basis(const glm::dvec3& n, glm::dvec3& t1, glm::dvec3& t2) {
  const glm::dvec3 a = std::fabs(n.x) < 0.6 ? glm::dvec3(1, 0, 0) : glm::dvec3(0, 1, 0);
  t1 = glm::normalize(glm::cross(a, n));
  t2 = glm::cross(n, t1);
}

namespace {

// Exponents (a, b) of the monomials x^a y^b, in monomials()'s order.
constexpr int k_exp_x[10] = {0, 1, 0, 2, 1, 0, 3, 2, 1, 0};
constexpr int k_exp_y[10] = {0, 0, 1, 0, 1, 2, 0, 1, 2, 3};

// The pairs (a, b) with a + b <= n as one flat list (a-major, b inner): its
// size and a pair's place in it.
template <int n>
struct MomentList {
  static constexpr int size = (n + 1) * (n + 2) / 2;
  static constexpr int at(int i, int j) { // place of (i, j): rows i' < i first
    return i * (n + 1) - i * (i - 1) / 2 + j;
  }
};

// The fit with NC coefficients (degree D). The normal equations' entries are
// weighted moments sum w x^a y^b with a + b <= 2D (15 for a quadric, 28 for a
// cubic, against 36 or 100 products a row), and the right side's sum w z x^a
// y^b with a + b <= D: the neighbour loop accumulates only those (unrolled,
// in registers where they fit), and the fixed-size matrix is assembled from
// them once. Solved by Cholesky (the system is regularised positive
// definite), LDLT where that fails.
template <int NC, int D>
bool fit_fixed(const std::vector<glm::dvec3>& points, const std::vector<Neighbour>& neighbours, const glm::dvec3& p,
               const glm::dvec3& axis, double support, SurfaceFrame& frame, double* residual) {
  constexpr int M = 2 * D;
  glm::dvec3 t1, t2;
  tangent_basis(axis, t1, t2);
  double moment[MomentList<M>::size] = {}, rhs[MomentList<D>::size] = {};
  const double inv_support = 1.0 / support, inv_support2 = inv_support * inv_support;
  int weighted = 0;
  for (const Neighbour& nb : neighbours) {
    const double s = 1 - nb.distance2 * inv_support2;
    if (!(s > 0)) continue;
    const glm::dvec3 d = (points[nb.index] - p) * inv_support;
    const double x = glm::dot(d, t1), y = glm::dot(d, t2), z = glm::dot(d, axis), w = s * s;
    // w x^a and y^b, then each moment one product: the loops below unroll to
    // constant indices, so the powers and sums stay in registers (a table of
    // exponents read per moment cost twice the instructions).
    double wx[M + 1], yp[M + 1];
    wx[0] = w, yp[0] = 1;
#pragma GCC unroll 8
    for (int k = 1; k <= M; ++k) wx[k] = wx[k - 1] * x, yp[k] = yp[k - 1] * y;
    int k = 0;
#pragma GCC unroll 8
    for (int a = 0; a <= M; ++a)
#pragma GCC unroll 8
      for (int b = 0; a + b <= M; ++b) moment[k++] += wx[a] * yp[b];
    k = 0;
#pragma GCC unroll 8
    for (int a = 0; a <= D; ++a)
#pragma GCC unroll 8
      for (int b = 0; a + b <= D; ++b) rhs[k++] += z * (wx[a] * yp[b]);
    ++weighted;
  }
  if (weighted < NC) return false;
  Eigen::Matrix<double, NC, NC> ata;
  Eigen::Matrix<double, NC, 1> atz;
  for (int i = 0; i < NC; ++i) {
    atz(i) = rhs[MomentList<D>::at(k_exp_x[i], k_exp_y[i])];
    for (int j = 0; j < NC; ++j) ata(i, j) = moment[MomentList<M>::at(k_exp_x[i] + k_exp_x[j], k_exp_y[i] + k_exp_y[j])];
  }
  ata.diagonal().array() += 1e-10 * (ata.trace() / NC + 1e-300);
  Eigen::Matrix<double, NC, 1> c;
  const Eigen::LLT<Eigen::Matrix<double, NC, NC>> llt(ata);
  if (llt.info() == Eigen::Success) c = llt.solve(atz);
  else c = ata.ldlt().solve(atz);
  if (!c.allFinite()) return false;
  if (residual) *residual = support * weighted_residual(points, neighbours, p, t1, t2, axis, support, D, c);
  const double h = support;
  frame.position = p;
  return frame_from_jet(c(1), c(2), 2 * c(3) / h, c(4) / h, 2 * c(5) / h, t1, t2, axis, frame);
}

} // namespace

bool jet_frame(const std::vector<glm::dvec3>& points, const std::vector<Neighbour>& neighbours, const glm::dvec3& p,
               const glm::dvec3& axis, double support, int degree, SurfaceFrame& frame, double* residual) {
  if (static_cast<int>(neighbours.size()) < coefficient_count(degree) || !(support > 0)) return false;
  return degree == 3 ? fit_fixed<10, 3>(points, neighbours, p, axis, support, frame, residual)
                     : fit_fixed<6, 2>(points, neighbours, p, axis, support, frame, residual);
}

} // namespace dp::mesh_detail

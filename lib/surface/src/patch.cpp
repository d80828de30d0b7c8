// Patch construction and validation, and exact evaluation: tensor products of
// the B-spline basis (bspline_basis.hpp) and rational surface derivatives
// (Piegl & Tiller, The NURBS Book, A4.4), up to second order. Bezier patches
// are B-spline patches with single-span knots.
#include <dp/patch.hpp>

#include "bspline_basis.hpp"

#include <algorithm>
#include <cmath>
#include <string>

namespace dp {
namespace {

using detail::basis_derivs;
using detail::BasisDerivs;
using detail::find_span;
using detail::k_max_degree;

double clamp_param(double t, double lo, double hi) { return std::clamp(t, lo, hi); }

// Homogeneous derivatives A^(k,l) for (k,l) in the order 00,10,01,20,11,02.
enum { D00, D10, D01, D20, D11, D02 };

SurfaceDerivatives rational_derivatives(const glm::dvec4 (&h)[6], bool rational) {
  SurfaceDerivatives d;
  if (!rational) {
    d.p = glm::dvec3(h[D00]);
    d.pu = glm::dvec3(h[D10]);
    d.pv = glm::dvec3(h[D01]);
    d.puu = glm::dvec3(h[D20]);
    d.puv = glm::dvec3(h[D11]);
    d.pvv = glm::dvec3(h[D02]);
    return d;
  }
  const double w = h[D00].w;
  const double wu = h[D10].w, wv = h[D01].w, wuu = h[D20].w, wuv = h[D11].w, wvv = h[D02].w;
  const double inv = 1.0 / w;
  d.p = glm::dvec3(h[D00]) * inv;
  d.pu = (glm::dvec3(h[D10]) - wu * d.p) * inv;
  d.pv = (glm::dvec3(h[D01]) - wv * d.p) * inv;
  d.puu = (glm::dvec3(h[D20]) - 2.0 * wu * d.pu - wuu * d.p) * inv;
  d.puv = (glm::dvec3(h[D11]) - wu * d.pv - wv * d.pu - wuv * d.p) * inv;
  d.pvv = (glm::dvec3(h[D02]) - 2.0 * wv * d.pv - wvv * d.p) * inv;
  return d;
}

Status validate_knots(const char* dir, int degree, int count, const std::vector<double>& knots) {
  if (degree < 1 || degree > k_max_degree)
    return make_error(ErrorCode::invalid_argument,
                      std::string("degree in ") + dir + " must be 1.." + std::to_string(k_max_degree) +
                          ", got " + std::to_string(degree));
  if (count < degree + 1)
    return make_error(ErrorCode::invalid_argument, std::string("need at least degree+1 = ") +
                                                       std::to_string(degree + 1) + " control points in " +
                                                       dir + ", got " + std::to_string(count));
  if (knots.size() != std::size_t(count + degree + 1))
    return make_error(ErrorCode::invalid_argument,
                      std::string("knot vector in ") + dir + " needs count+degree+1 = " +
                          std::to_string(count + degree + 1) + " values, got " + std::to_string(knots.size()));
  for (std::size_t i = 0; i < knots.size(); ++i) {
    if (!std::isfinite(knots[i]))
      return make_error(ErrorCode::non_finite, std::string("knot ") + std::to_string(i) + " in " + dir +
                                                   " is not finite");
    if (i > 0 && knots[i] < knots[i - 1])
      return make_error(ErrorCode::invalid_argument,
                        std::string("knot vector in ") + dir + " decreases at index " + std::to_string(i));
  }
  if (!(knots[degree] < knots[count]))
    return make_error(ErrorCode::invalid_argument, std::string("knot vector in ") + dir + " has an empty domain");
  for (std::size_t i = 0; i + std::size_t(degree) + 1 < knots.size(); ++i)
    if (knots[i] == knots[i + std::size_t(degree) + 1])
      return make_error(ErrorCode::invalid_argument, std::string("knot multiplicity in ") + dir +
                                                         " exceeds degree+1 at index " + std::to_string(i));
  return {};
}

Result<Patch> make_patch(int degree_u, int degree_v, int count_u, int count_v, std::vector<double> knots_u,
                         std::vector<double> knots_v, std::span<const glm::dvec3> points,
                         std::span<const double> weights) {
  Patch patch;
  patch.degree_u = degree_u;
  patch.degree_v = degree_v;
  patch.count_u = count_u;
  patch.count_v = count_v;
  patch.knots_u = std::move(knots_u);
  patch.knots_v = std::move(knots_v);
  const std::size_t n = std::size_t(std::max(count_u, 0)) * std::size_t(std::max(count_v, 0));
  if (points.size() != n)
    return make_error(ErrorCode::invalid_argument, "expected " + std::to_string(n) + " control points, got " +
                                                       std::to_string(points.size()));
  if (!weights.empty() && weights.size() != n)
    return make_error(ErrorCode::invalid_argument,
                      "expected " + std::to_string(n) + " weights, got " + std::to_string(weights.size()));
  patch.rational = false;
  patch.control.resize(n);
  for (std::size_t k = 0; k < n; ++k) {
    const double w = weights.empty() ? 1.0 : weights[k];
    if (w != 1.0) patch.rational = true;
    patch.control[k] = glm::dvec4(points[k] * w, w);
  }
  if (Status s = validate_knots("u", degree_u, count_u, patch.knots_u); !s) return s.error();
  if (Status s = validate_knots("v", degree_v, count_v, patch.knots_v); !s) return s.error();
  patch.u0 = patch.knots_u[degree_u];
  patch.u1 = patch.knots_u[count_u];
  patch.v0 = patch.knots_v[degree_v];
  patch.v1 = patch.knots_v[count_v];
  if (Status s = validate_patch(patch); !s) return s.error();
  return patch;
}

} // namespace

Result<Patch> make_bezier_patch(int degree_u, int degree_v, std::span<const glm::dvec3> points,
                                std::span<const double> weights) {
  auto bezier_knots = [](int degree) {
    std::vector<double> k(std::size_t(2 * (degree + 1)), 0.0);
    std::fill(k.begin() + degree + 1, k.end(), 1.0);
    return k;
  };
  if (degree_u < 1 || degree_v < 1 || degree_u > k_max_degree || degree_v > k_max_degree)
    return make_error(ErrorCode::invalid_argument, "Bezier degrees must be 1.." + std::to_string(k_max_degree) +
                                                       ", got " + std::to_string(degree_u) + " " +
                                                       std::to_string(degree_v));
  return make_patch(degree_u, degree_v, degree_u + 1, degree_v + 1, bezier_knots(degree_u),
                    bezier_knots(degree_v), points, weights);
}

Result<Patch> make_bspline_patch(int degree_u, int degree_v, int count_u, int count_v,
                                 std::vector<double> knots_u, std::vector<double> knots_v,
                                 std::span<const glm::dvec3> points, std::span<const double> weights) {
  return make_patch(degree_u, degree_v, count_u, count_v, std::move(knots_u), std::move(knots_v), points,
                    weights);
}

Status validate_patch(const Patch& patch) {
  if (Status s = validate_knots("u", patch.degree_u, patch.count_u, patch.knots_u); !s) return s;
  if (Status s = validate_knots("v", patch.degree_v, patch.count_v, patch.knots_v); !s) return s;
  if (patch.control.size() != std::size_t(patch.count_u) * std::size_t(patch.count_v))
    return make_error(ErrorCode::invalid_argument, "control point count does not match count_u * count_v");
  for (std::size_t k = 0; k < patch.control.size(); ++k) {
    const glm::dvec4& c = patch.control[k];
    if (!std::isfinite(c.x) || !std::isfinite(c.y) || !std::isfinite(c.z) || !std::isfinite(c.w))
      return make_error(ErrorCode::non_finite, "control point " + std::to_string(k) + " is not finite");
    if (!(c.w > 0.0))
      return make_error(ErrorCode::invalid_argument,
                        "control point " + std::to_string(k) + " has a non-positive weight");
  }
  const double ku0 = patch.knots_u[patch.degree_u], ku1 = patch.knots_u[patch.count_u];
  const double kv0 = patch.knots_v[patch.degree_v], kv1 = patch.knots_v[patch.count_v];
  if (!(patch.u0 >= ku0 && patch.u1 <= ku1 && patch.u0 < patch.u1 && patch.v0 >= kv0 && patch.v1 <= kv1 &&
        patch.v0 < patch.v1))
    return make_error(ErrorCode::invalid_argument, "parameter domain is empty or outside the knot range");
  return {};
}

namespace {

// Sum over the (p+1) x (q+1) support of basis products for all six derivative pairs.
void homogeneous_derivs(const Patch& patch, const BasisDerivs& bu, const BasisDerivs& bv, glm::dvec4 (&h)[6]) {
  const int p = patch.degree_u, q = patch.degree_v;
  for (auto& x : h) x = glm::dvec4(0.0);
  for (int a = 0; a <= p; ++a) {
    const glm::dvec4* row = &patch.control[std::size_t(bu.span - p + a) * std::size_t(patch.count_v)];
    glm::dvec4 c0(0.0), c1(0.0), c2(0.0); // v-derivatives 0,1,2 of this u-row
    for (int b = 0; b <= q; ++b) {
      const glm::dvec4& P = row[bv.span - q + b];
      c0 += bv.ders[0][b] * P;
      c1 += bv.ders[1][b] * P;
      c2 += bv.ders[2][b] * P;
    }
    h[D00] += bu.ders[0][a] * c0;
    h[D10] += bu.ders[1][a] * c0;
    h[D20] += bu.ders[2][a] * c0;
    h[D01] += bu.ders[0][a] * c1;
    h[D11] += bu.ders[1][a] * c1;
    h[D02] += bu.ders[0][a] * c2;
  }
}

} // namespace

SurfaceDerivatives evaluate(const Patch& patch, double u, double v) {
  u = clamp_param(u, patch.u0, patch.u1);
  v = clamp_param(v, patch.v0, patch.v1);
  BasisDerivs bu, bv;
  basis_derivs(patch.degree_u, patch.knots_u, find_span(patch.degree_u, patch.count_u, patch.knots_u, u), u, bu);
  basis_derivs(patch.degree_v, patch.knots_v, find_span(patch.degree_v, patch.count_v, patch.knots_v, v), v, bv);
  glm::dvec4 h[6];
  homogeneous_derivs(patch, bu, bv, h);
  return rational_derivatives(h, patch.rational);
}

namespace {

// evaluate_grid, with the second derivatives (Order 2) or without (Order 1:
// their sums are skipped, and what lands in puu, puv and pvv is meaningless). The sums kept are the same
// operations in the same order either way, so p, pu and pv agree bit for bit.
template <int Order>
void evaluate_grid_to(const Patch& patch, std::span<const double> us, std::span<const double> vs,
                      std::span<SurfaceDerivatives> out) {
  const int p = patch.degree_u, q = patch.degree_v;
  std::vector<BasisDerivs> bv(vs.size());
  for (std::size_t j = 0; j < vs.size(); ++j) {
    const double v = clamp_param(vs[j], patch.v0, patch.v1);
    basis_derivs(q, patch.knots_v, find_span(q, patch.count_v, patch.knots_v, v), v, bv[j]);
  }
  // Per u: contract the u-basis with the control net once, leaving a row of
  // count_v homogeneous points for each u-derivative order.
  std::vector<glm::dvec4> row0(std::size_t(patch.count_v)), row1(row0.size()), row2(row0.size());
  BasisDerivs bu;
  for (std::size_t i = 0; i < us.size(); ++i) {
    const double u = clamp_param(us[i], patch.u0, patch.u1);
    basis_derivs(p, patch.knots_u, find_span(p, patch.count_u, patch.knots_u, u), u, bu);
    std::fill(row0.begin(), row0.end(), glm::dvec4(0.0));
    std::fill(row1.begin(), row1.end(), glm::dvec4(0.0));
    if constexpr (Order == 2) std::fill(row2.begin(), row2.end(), glm::dvec4(0.0));
    for (int a = 0; a <= p; ++a) {
      const glm::dvec4* src = &patch.control[std::size_t(bu.span - p + a) * std::size_t(patch.count_v)];
      const double n0 = bu.ders[0][a], n1 = bu.ders[1][a], n2 = bu.ders[2][a];
      for (int c = 0; c < patch.count_v; ++c) {
        row0[std::size_t(c)] += n0 * src[c];
        row1[std::size_t(c)] += n1 * src[c];
        if constexpr (Order == 2) row2[std::size_t(c)] += n2 * src[c];
      }
    }
    for (std::size_t j = 0; j < vs.size(); ++j) {
      const BasisDerivs& b = bv[j];
      glm::dvec4 h[6] = {glm::dvec4(0.0), glm::dvec4(0.0), glm::dvec4(0.0),
                         glm::dvec4(0.0), glm::dvec4(0.0), glm::dvec4(0.0)};
      for (int k = 0; k <= q; ++k) {
        const std::size_t c = std::size_t(b.span - q + k);
        const double m0 = b.ders[0][k], m1 = b.ders[1][k], m2 = b.ders[2][k];
        h[D00] += m0 * row0[c];
        h[D01] += m1 * row0[c];
        h[D10] += m0 * row1[c];
        if constexpr (Order == 2) {
          h[D02] += m2 * row0[c];
          h[D11] += m1 * row1[c];
          h[D20] += m0 * row2[c];
        }
      }
      out[i * vs.size() + j] = rational_derivatives(h, patch.rational);
    }
  }
}

} // namespace

void evaluate_grid(const Patch& patch, std::span<const double> us, std::span<const double> vs,
                   std::span<SurfaceDerivatives> out) {
  evaluate_grid_to<2>(patch, us, vs, out);
}

void evaluate_grid_first(const Patch& patch, std::span<const double> us, std::span<const double> vs,
                         std::span<SurfaceDerivatives> out) {
  evaluate_grid_to<1>(patch, us, vs, out);
}

} // namespace dp

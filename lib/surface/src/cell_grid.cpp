// Cell-centre evaluation in lanes (cell_grid.hpp). The accumulation order of
// every sum is evaluate_grid's (patch.cpp): row sums over the u basis term by
// term from zero, then per point the v basis term by term from zero, then the
// rational quotient rule of rational_derivatives.
#include "cell_grid.hpp"

#include "bspline_basis.hpp"

#include <algorithm>
#include <cstring>

namespace dp::detail {
namespace {

constexpr std::size_t L = k_lanes;
// Homogeneous derivative sums A^(k,l), as patch.cpp orders them.
enum { D00, D10, D01, D20, D11, D02 };

} // namespace

SurfaceDerivatives lane_derivatives(const DerivativeLanes& d, std::size_t l) {
  auto at = [l](const double (&x)[3][L]) { return glm::dvec3(x[0][l], x[1][l], x[2][l]); };
  return {at(d.p), at(d.pu), at(d.pv), at(d.puu), at(d.puv), at(d.pvv)};
}

CellGrid::CellGrid(const Patch& patch, std::size_t n)
    : patch_(patch), blocks_((n + L - 1) / L), terms_(std::size_t(patch.degree_v) + 1), us_(n), vs_(n),
      col_basis_(blocks_ * 3 * terms_ * L), col_first_(blocks_ * L), same_span_(blocks_),
      row_(3 * 4 * std::size_t(patch.count_v)) {
  const double du = (patch.u1 - patch.u0) / double(n), dv = (patch.v1 - patch.v0) / double(n);
  for (std::size_t i = 0; i < n; ++i) us_[i] = patch.u0 + (double(i) + 0.5) * du;
  for (std::size_t j = 0; j < n; ++j) vs_[j] = patch.v0 + (double(j) + 0.5) * dv;
  const int q = patch.degree_v;
  BasisDerivs bv;
  for (std::size_t b = 0; b < blocks_; ++b) {
    for (std::size_t l = 0; l < L; ++l) {
      const double v = std::clamp(vs_[std::min(b * L + l, n - 1)], patch.v0, patch.v1);
      basis_derivs(q, patch.knots_v, find_span(q, patch.count_v, patch.knots_v, v), v, bv);
      col_first_[b * L + l] = bv.span - q;
      for (std::size_t d = 0; d < 3; ++d)
        for (std::size_t k = 0; k < terms_; ++k) col_basis_[((b * 3 + d) * terms_ + k) * L + l] = bv.ders[d][k];
    }
    const int* first = &col_first_[b * L];
    same_span_[b] = std::all_of(first, first + L, [&](int f) { return f == first[0]; });
  }
}

void CellGrid::set_row(std::size_t i) {
  const Patch& patch = patch_;
  const int p = patch.degree_u;
  const std::size_t cv = std::size_t(patch.count_v);
  const double u = std::clamp(us_[i], patch.u0, patch.u1);
  BasisDerivs bu;
  basis_derivs(p, patch.knots_u, find_span(p, patch.count_u, patch.knots_u, u), u, bu);
  std::fill(row_.begin(), row_.end(), 0.0);
  for (int a = 0; a <= p; ++a) {
    const glm::dvec4* src = &patch.control[std::size_t(bu.span - p + a) * cv];
    const double n0 = bu.ders[0][a], n1 = bu.ders[1][a], n2 = bu.ders[2][a];
    for (std::size_t k = 0; k < cv; ++k)
      for (std::size_t c = 0; c < 4; ++c) {
        const double x = src[k][int(c)];
        row_[(0 * 4 + c) * cv + k] += n0 * x;
        row_[(1 * 4 + c) * cv + k] += n1 * x;
        row_[(2 * 4 + c) * cv + k] += n2 * x;
      }
  }
}

namespace {

// Four doubles with lane-wise IEEE arithmetic (a GCC and Clang vector
// extension; one AVX register, two SSE2 ones): the contraction's six sums stay
// in registers, which loops over lane arrays do not achieve.
typedef double V4 __attribute__((vector_size(4 * sizeof(double))));

// The homogeneous sums of one block for `coords` coordinates:
// sums[e][c * L + l] = sum over k of basis[d(e)][k][l] * row[r(e)][c][first[l] + k],
// e in patch.cpp's order (D00 ... D02), each sum from zero in term order.
// basis: the block's column basis (derivative order d at d * terms * L);
// row: CellGrid::row_. SameSpan: every lane reads the same row values, so
// each is loaded once and broadcast.
template <bool SameSpan>
[[gnu::always_inline]] inline void contract_lanes(const double* basis, const int* first, std::size_t terms,
                                                  const double* row, std::size_t cv, std::size_t coords,
                                                  double* const (&sums)[6]) {
  const std::size_t dm = terms * L;
  for (std::size_t l = 0; l < L; l += 4) {
    std::size_t f[4];
    for (std::size_t i = 0; i < 4; ++i) f[i] = std::size_t(first[SameSpan ? 0 : l + i]);
    for (std::size_t c = 0; c < coords; ++c) {
      const double* r0 = row + (0 * 4 + c) * cv;
      const double* r1 = row + (1 * 4 + c) * cv;
      const double* r2 = row + (2 * 4 + c) * cv;
      V4 a00 = {}, a01 = {}, a10 = {}, a02 = {}, a11 = {}, a20 = {};
      for (std::size_t k = 0; k < terms; ++k) {
        V4 x0, x1, x2;
        if constexpr (SameSpan) {
          const double y0 = r0[f[0] + k], y1 = r1[f[0] + k], y2 = r2[f[0] + k];
          x0 = V4{y0, y0, y0, y0}, x1 = V4{y1, y1, y1, y1}, x2 = V4{y2, y2, y2, y2};
        } else {
          x0 = V4{r0[f[0] + k], r0[f[1] + k], r0[f[2] + k], r0[f[3] + k]};
          x1 = V4{r1[f[0] + k], r1[f[1] + k], r1[f[2] + k], r1[f[3] + k]};
          x2 = V4{r2[f[0] + k], r2[f[1] + k], r2[f[2] + k], r2[f[3] + k]};
        }
        const double* mk = basis + k * L + l;
        V4 m0, m1, m2; // no function returns a V4: that would change the ABI between the clones
        std::memcpy(&m0, mk, sizeof m0), std::memcpy(&m1, mk + dm, sizeof m1), std::memcpy(&m2, mk + 2 * dm, sizeof m2);
        a00 += m0 * x0;
        a01 += m1 * x0;
        a10 += m0 * x1;
        a02 += m2 * x0;
        a11 += m1 * x1;
        a20 += m0 * x2;
      }
      const std::size_t o = c * L + l;
      std::memcpy(sums[D00] + o, &a00, sizeof a00), std::memcpy(sums[D10] + o, &a10, sizeof a10);
      std::memcpy(sums[D01] + o, &a01, sizeof a01), std::memcpy(sums[D20] + o, &a20, sizeof a20);
      std::memcpy(sums[D11] + o, &a11, sizeof a11), std::memcpy(sums[D02] + o, &a02, sizeof a02);
    }
  }
}

// contract_lanes, cloned for AVX2 where the processor has it, which changes
// no result: the same IEEE operations, no fused multiply-add.
__attribute__((target_clones("avx2", "default"))) void contract(const double* basis, const int* first,
                                                                  bool same_span, std::size_t terms,
                                                                  const double* row, std::size_t cv,
                                                                  std::size_t coords, double* const (&sums)[6]) {
  if (same_span) contract_lanes<true>(basis, first, terms, row, cv, coords, sums);
  else contract_lanes<false>(basis, first, terms, row, cv, coords, sums);
}

} // namespace

// A polynomial patch's sums are its derivatives; a rational one's go through
// rational_derivatives' quotient rule (patch.cpp), lane by lane.
void CellGrid::evaluate(std::size_t b, DerivativeLanes& out) const {
  const double* basis = &col_basis_[b * 3 * terms_ * L];
  const std::size_t cv = std::size_t(patch_.count_v);
  if (!patch_.rational) {
    double* const sums[6] = {out.p[0], out.pu[0], out.pv[0], out.puu[0], out.puv[0], out.pvv[0]}; // D00 ... D02
    contract(basis, &col_first_[b * L], same_span_[b] != 0, terms_, row_.data(), cv, 3, sums);
    return;
  }
  double h[6][4][L];
  double* const sums[6] = {h[0][0], h[1][0], h[2][0], h[3][0], h[4][0], h[5][0]};
  contract(basis, &col_first_[b * L], same_span_[b] != 0, terms_, row_.data(), cv, 4, sums);
  for (std::size_t l = 0; l < L; ++l) {
    const double wu = h[D10][3][l], wv = h[D01][3][l];
    const double wuu = h[D20][3][l], wuv = h[D11][3][l], wvv = h[D02][3][l];
    const double inv = 1.0 / h[D00][3][l];
    for (std::size_t c = 0; c < 3; ++c) {
      const double p = h[D00][c][l] * inv;
      const double pu = (h[D10][c][l] - wu * p) * inv, pv = (h[D01][c][l] - wv * p) * inv;
      out.p[c][l] = p, out.pu[c][l] = pu, out.pv[c][l] = pv;
      out.puu[c][l] = (h[D20][c][l] - 2.0 * wu * pu - wuu * p) * inv;
      out.puv[c][l] = (h[D11][c][l] - wu * pv - wv * pu - wuv * p) * inv;
      out.pvv[c][l] = (h[D02][c][l] - 2.0 * wv * pv - wvv * p) * inv;
    }
  }
}

} // namespace dp::detail

// The true surface on a rectangle of a patch's cell-centre grid, and the
// witnesses simplification places on it. Internal to dp_simplify: shared by
// the tile pass and the border fix-up, so both see bit-identical witnesses.
#pragma once

#include <dp/coverage.hpp>
#include <dp/error.hpp>
#include <dp/patch.hpp>

#include <glm/geometric.hpp>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <vector>

namespace dp::detail {

// Rows [r0, r1) x columns [c0, c1) of patch's n x n cell-centre grid (the
// points sample_surface gives), row-major into out ((r1 - r0) x (c1 - c0)).
// Evaluates 16 rows at a time, so the scratch is 16 rows of derivatives; each
// point is computed alone, so a rectangle's points equal the whole grid's bit
// for bit. 0 <= r0 < r1 <= n, likewise for the columns.
Status sample_surface_rect(const Patch& patch, std::size_t n, bool flip, std::size_t r0, std::size_t r1,
                           std::size_t c0, std::size_t c1, std::vector<SurfaceSample>& out);

// A true-surface point a DP answers for, with the margin within which the
// surface around it must be covered too.
struct Witness {
  SurfaceSample sample;
  float margin;
};

// The witnesses of cells [i0, i0 + rows) x [j0, j0 + cols) of a patch sampled
// on a grid x grid grid, density x density a cell, on the witness grid of
// grid * density cell centres. visit(cell_row, cell_col, k, witness) for k =
// (row in cell) * density + (column in cell), rows and cells in order. The
// margin is half the diagonal of the witness's cell from the distances to
// its witness-grid neighbours (one ring beyond the cells is evaluated for
// it), so the balls around the witnesses cover the patch up to its border.
// scratch holds the evaluated rectangle between calls (reused, so a tile
// allocates it once).
template <class Visit>
Status for_each_witness(const Patch& patch, std::size_t grid, std::size_t density, bool flip, std::size_t i0,
                        std::size_t j0, std::size_t rows, std::size_t cols, std::vector<SurfaceSample>& scratch,
                        Visit&& visit) {
  const std::size_t wg = grid * density;
  const std::size_t r0 = i0 * density, r1 = (i0 + rows) * density, c0 = j0 * density, c1 = (j0 + cols) * density;
  // One ring more where the patch goes on, for the margins.
  const std::size_t er0 = r0 > 0 ? r0 - 1 : 0, er1 = std::min(wg, r1 + 1);
  const std::size_t ec0 = c0 > 0 ? c0 - 1 : 0, ec1 = std::min(wg, c1 + 1);
  if (Status s = sample_surface_rect(patch, wg, flip, er0, er1, ec0, ec1, scratch); !s) return s;
  const std::size_t width = ec1 - ec0;
  auto at = [&](std::size_t r, std::size_t c) -> const SurfaceSample& { return scratch[(r - er0) * width + (c - ec0)]; };
  for (std::size_t r = r0; r < r1; ++r)
    for (std::size_t c = c0; c < c1; ++c) {
      const SurfaceSample& x = at(r, c);
      float du = 0.0f, dv = 0.0f;
      if (r > 0) du = std::max(du, glm::length(at(r - 1, c).position - x.position));
      if (r + 1 < wg) du = std::max(du, glm::length(at(r + 1, c).position - x.position));
      if (c > 0) dv = std::max(dv, glm::length(at(r, c - 1).position - x.position));
      if (c + 1 < wg) dv = std::max(dv, glm::length(at(r, c + 1).position - x.position));
      visit((r - r0) / density, (c - c0) / density, (r % density) * density + (c % density),
            Witness{x, 0.5f * std::sqrt(du * du + dv * dv)});
    }
  return {};
}

} // namespace dp::detail

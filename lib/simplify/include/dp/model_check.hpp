// A numerical self-check of a built model: the closed-form curvatures against
// finite differences of the surface, the orthonormality of the stored DP
// frames, and the holes fraction (coverage.hpp), for any model.
#pragma once

#include <dp/coverage.hpp>
#include <dp/differential_point.hpp>
#include <dp/error.hpp>
#include <dp/patch.hpp>

#include <cstdint>
#include <span>

namespace dp {

struct ModelCheck {
  // Largest |k_closed_form - k_finite_difference| / max(|k|, 1 / diagonal)
  // over every checked point and both principal curvatures.
  double worst_curvature_error = 0;
  std::uint64_t curvature_points = 0; // regular points compared
  std::uint64_t curvature_skipped = 0; // points where either frame does not exist (singular)
  // Largest deviation of the DPs' (dir_u, dir_v, normal) from a right-handed
  // orthonormal frame: lengths from 1, pairwise dots, |dir_u x dir_v - normal|.
  double worst_orthonormality = 0;
  std::uint64_t nonfinite_dps = 0;
  HolesReport holes;
};

// Curvatures at the cell centres of a check_grid x check_grid grid per patch,
// with the closed form (geometry.hpp) and with derivatives from central
// differences of positions (step 1e-4 of the parameter span: truncation and
// rounding error both near 1e-8 relative). Holes on a holes_grid grid per patch.
// The model is in the DPs' frame: relative_to(world model, the DPs' origin).
Result<ModelCheck> check_model(const Model& model, std::span<const DifferentialPoint> dps, bool flipped,
                               double epsilon, int check_grid, int holes_grid);

} // namespace dp

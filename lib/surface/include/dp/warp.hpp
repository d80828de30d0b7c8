// A deterministic random rotation plus a smooth warp of a model's control
// points: turns the teapot (a surface of revolution) into a model with no
// symmetry for a grid-order predictor to exploit. Shared control points move
// identically, so patches stay joined.
#pragma once

#include <dp/patch.hpp>

#include <cstdint>

namespace dp {

// p' = R (p - c) + c + A * sin(2 pi F (p - c) . d_k / D + phi_k) along each axis
// k, with c and D the control points' bounding-box centre and diagonal,
// A = 0.03 D, F = 1.5, and R, d_k, phi_k drawn from `seed` (the same seed
// gives the same model on every platform).
Model warp_model(const Model& model, std::uint64_t seed);

} // namespace dp
